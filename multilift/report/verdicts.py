"""A verdict row per paper claim (multilift/report/claims.py): effect, interval, n, verdict.

The rules (docs/metrics.md, "Verdicts"): a claim is inconclusive when a cell has fewer than
MIN_SEEDS seeds with a value, a cell has a seed under an older task revision ("old
definitions"), the two cells' seeds were not all trained for the same env steps ("budgets
differ"), a cell is still rising (multilift/report/convergence.py; not for a fall
claim, which is about the curve's shape), or the 95 % interval does not decide; else reproduced
when the interval lies on the claimed side of 0 (of the claim's size, where it states one;
inside the margin, for "equal"), contradicted when it lies on the other (wholly outside the
margin, for "equal").

`python -m multilift.report.verdicts [--reports reports]` writes the "Verdicts" section of
<reports>/README.md from the <ablation>/verdicts.csv files beside it. Never imports jax.
"""

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from multilift.counts import counted
from multilift.envs.revision import TASK_REVISION
from multilift.eval import metrics as m
from multilift.markdown import table as markdown
from multilift.pipeline import layout
from multilift.report import convergence, results
from multilift.report.claims import CLAIMS, FAILS_TO_FLY, FAILS_TO_TRACK, Claim
from multilift.report.intervals import Interval, clipped, rate_difference, seed_difference, widened
from multilift.report.tables import survivors_only

REPRODUCED, CONTRADICTED, INCONCLUSIVE = "reproduced", "contradicted", "inconclusive"
MIN_SEEDS = 3
VERDICTS_FILE = "verdicts.csv"  # reports/<ablation>/verdicts.csv
# reports/compute/verdicts.csv: the claims on computation against team size, from the compute
# study's timings (multilift/report/compute_claims.py), listed after the ablations'.
COMPUTE_FOLDER = "compute"
AS_CLAIMED, AGAINST = "as claimed", "against the claim"
# What holds an inconclusive verdict (verdicts.csv `holds`, the README's count line): each reason
# of `decide` (and of compute_claims) is of one kind, a row's kinds in its reasons' order.
HOLDS = {
    "results": "a cell without results",
    "samples": f"fewer than {MIN_SEEDS} seeds with data, or too few timings",
    "old": "old definitions",
    "budgets": "budgets that differ",
    "rising": "a cell still rising",
    "interval": "an interval that does not decide",
}
_PREFIXES = (("old definitions", "old"), ("budgets differ", "budgets"),
             ("still rising", "rising"), ("interval:", "interval"))
BEGIN = "<!-- verdicts: written by `python -m multilift.report.verdicts` (make report) -->"
END = "<!-- /verdicts -->"

# metric -> (label, unit, scale, digits) of its effect.
UNITS = {
    m.POS_RMSE: ("pos RMSE", "m", 1, 2), m.ATT_RMSE: ("att RMSE", "deg", 1, 1),
    m.CRASHED: ("crash rate", "pp", 100, 0), m.OSCILLATION: ("oscillation", "m", 1, 3),
    m.GROUND_CONTACTS: ("hanging-MAV ground contacts", "", 1, 1),
    m.RETURN: ("test-time return (one agent's)", "", 1, 2),
    results.TEAM_RETURN: ("training return (team)", "", 1, 2),
    "reward/pos": ("position reward per step", "", 1, 5),
    "reward/ori": ("orientation reward per step", "", 1, 5),
}
# NaN for a crashed repetition (survivors_only blanks the RMSEs of files written before).
SURVIVOR_METRICS = (m.POS_RMSE, m.ATT_RMSE, m.OSCILLATION)
# 0 or 1 per repetition: the interval also covers Newcombe's of the pooled repetitions.
RATE_METRICS = (m.CRASHED,)


@dataclasses.dataclass(frozen=True)
class Evidence:
    """What our cells say about one claim."""

    effect: Interval  # a - b (a fall: in percentage points of the peak)
    seeds: dict  # {cell: seeds with a value}
    old: tuple[str, ...] = ()  # cells with a seed under an older task revision
    rising: tuple[str, ...] = ()  # cells still rising (convergence.still_rising)
    margin: float = math.nan  # "equal": the absolute margin
    size: float = math.nan  # a claim with size_percent: that % of b's mean, absolute
    budgets: str = ""  # where the cells' finished seeds differ in env steps: each cell's
    note: str = ""
    missing: dict = dataclasses.field(default_factory=dict)  # {cell: why it has no value}


def reading(direction: str, effect: Interval, margin: float = math.nan,
            size: float = 0.0) -> str:
    """What the interval alone says: AS_CLAIMED, AGAINST, or why it does not decide. A
    directional claim with a size > 0 reads the interval against +size ("greater") or -size
    ("less") instead of 0."""
    if not effect.bounded:
        return "no interval"
    low, high = effect.low, effect.high
    if direction == "equal":
        if -margin < low and high < margin:
            return AS_CLAIMED
        return AGAINST if low > margin or high < -margin else "overlaps the margin"
    if direction == "greater":
        low, high = -high, -low
    if high < -size:
        return AS_CLAIMED
    if low > -size:
        return AGAINST
    return "contains the claimed size" if size else "contains 0"


def claim_size(claim: Claim, evidence: Evidence) -> float:
    """The least |a - b| the claim states, in the metric's unit (0: none): its `size`, or
    its `size_percent` of cell b's mean (NaN where b has no value)."""
    return evidence.size if claim.size_percent else claim.size


def claim_reading(claim: Claim, evidence: Evidence) -> str:
    """`reading` of the claim's interval, against its direction, margin and size."""
    size = claim_size(claim, evidence)
    if math.isnan(size):
        return "no interval"
    return reading(claim.direction, evidence.effect, evidence.margin, size)


def decide(claim: Claim, evidence: Evidence) -> tuple[str, list[str]]:
    """(verdict, the reasons it is inconclusive; empty otherwise)."""
    reasons = []
    fewest = min(evidence.seeds.values())
    if fewest == 0:
        empty = [c for c, n in evidence.seeds.items() if n == 0]
        for why in dict.fromkeys(evidence.missing.get(c, "no data") for c in empty):
            reasons.append(f"{why}: " + ", ".join(
                claim.label(c) for c in empty if evidence.missing.get(c, "no data") == why))
    elif fewest < MIN_SEEDS:
        reasons.append(counted(fewest, "seed"))
    if evidence.old:
        reasons.append("old definitions")
    if evidence.budgets:
        reasons.append(f"budgets differ ({evidence.budgets})")
    if evidence.rising and claim.source != "fall":
        reasons.append("still rising: " + ", ".join(map(claim.label, evidence.rising)))
    said = claim_reading(claim, evidence)
    if said not in (AS_CLAIMED, AGAINST) and fewest:
        reasons.append(f"interval: {said}")
    if reasons:
        return INCONCLUSIVE, reasons
    return (REPRODUCED if said == AS_CLAIMED else CONTRADICTED), []


def holds(reasons: list[str]) -> str:
    """`rising; interval`: the HOLDS kinds of an inconclusive verdict's reasons, each once,
    in their order (empty for a verdict with none). A count leads a reason of too few samples
    (`2 seeds`, `5 rounds`); one that is none of the others names cells without results
    (`no survivors: local`, `not timed: 6 MAVs`)."""
    kinds = []
    for reason in reasons:
        kind = next((k for prefix, k in _PREFIXES if reason.startswith(prefix)), None)
        kind = kind or ("samples" if reason[:1].isdigit() else "results")
        if kind not in kinds:
            kinds.append(kind)
    return "; ".join(kinds)


@dataclasses.dataclass(frozen=True)
class _Cells:
    """One ablation's finished seeds, read once for all its claims."""

    done: pd.DataFrame  # results.cell_rows with state DONE
    curves: pd.DataFrame  # results.learning_curves
    changes: pd.DataFrame  # convergence.seed_changes

    @classmethod
    def of(cls, rows: pd.DataFrame) -> "_Cells":
        done = rows[rows["state"] == layout.DONE]
        curves = results.learning_curves(done)
        return cls(done, curves, convergence.seed_changes(curves))

    def old(self, cells) -> tuple[str, ...]:
        return tuple(c for c in cells
                     if (self.done.loc[self.done["cell"] == c, "task_revision"]
                         < TASK_REVISION).any())

    def budgets(self, cells, label) -> str:
        """`local 301,989,888; centralized 201,326,592`: each cell's env steps over its
        finished seeds, where they are not one number; empty where they are."""
        steps = {c: sorted({int(s) for s in self.done.loc[self.done["cell"] == c, "env_steps"]
                            .dropna()}) for c in cells}
        if len({s for values in steps.values() for s in values}) <= 1:
            return ""
        return "; ".join(f"{label(c)} {' / '.join(f'{s:,}' for s in values)}"
                         for c, values in steps.items() if values)

    def rising(self, cells) -> tuple[str, ...]:
        return tuple(c for c in cells
                     if convergence.still_rising(convergence.cell_change(self.changes, c)))


def _per_seed(frame: pd.DataFrame, cell: str, column: str) -> dict[int, np.ndarray]:
    """{seed: the cell's non-NaN values of column [R]}, seeds without any left out."""
    out = {}
    if column in frame:
        for seed, group in frame[frame["cell"] == cell].groupby("seed", sort=True):
            values = group[column].dropna().to_numpy(float)
            if values.size:
                out[int(seed)] = values
    return out


def _crash_note(runs: pd.DataFrame, claim: Claim) -> str:
    """`survivors only; crash rate vel 100 %, accbr 0 %` (the crash rates alone for a claim
    on the crash rate, nothing for a claim on a metric crashes do not blank)."""
    if claim.metric not in (*SURVIVOR_METRICS, m.CRASHED) or m.CRASHED not in runs:
        return ""
    rates = ", ".join(f"{claim.label(c)} "
                      f"{100 * runs.loc[runs['cell'] == c, m.CRASHED].mean():.0f} %"
                      for c in (claim.a, claim.b) if (runs["cell"] == c).any())
    return ("survivors only; " if claim.metric in SURVIVOR_METRICS else "") + (
        f"crash rate {rates}" if rates else "")


def _eval_values(claim: Claim, cells: _Cells) -> tuple[dict, str, dict]:
    """({cell: {seed: its repetitions' values [R]}}, a note, {cell: why it has no value}) of
    an eval claim."""
    runs = results.eval_runs(cells.done, claim.scenario)
    members = (claim.a, claim.b)
    if runs.empty:
        return {}, "", dict.fromkeys(members, f"not evaluated on {claim.scenario}")
    if claim.metric not in runs:
        return {}, "", dict.fromkeys(members, f"{claim.metric} not recorded")
    reps = {c: _per_seed(survivors_only(runs), c, claim.metric) for c in members}
    missing = {c: "no survivors" if claim.metric in SURVIVOR_METRICS and (runs["cell"] == c).any()
               else f"not evaluated on {claim.scenario}" for c in members if not reps[c]}
    return reps, _crash_note(runs, claim), missing


def _seed_values(claim: Claim, cells: _Cells, column: str) -> dict:
    """{cell: {seed: value}} of a training or fall claim: column of convergence.seed_changes."""
    changes = convergence.seed_changes(cells.curves, claim.metric).dropna(subset=[column])
    return {c: {int(s): float(v) for s, v in zip(g["seed"], g[column], strict=True)}
            for c, g in changes.groupby("cell")}


def evidence(claim: Claim, cells: _Cells) -> Evidence:
    """The effect of one claim with its interval, seeds, and the flags of its cells."""
    members = (claim.a, claim.b)
    if claim.source == "eval":
        reps, note, missing = _eval_values(claim, cells)
        means = {c: {s: float(v.mean()) for s, v in r.items()} for c, r in reps.items()}
    else:
        column = "fall_percent" if claim.source == "fall" else "late"
        reps, note, missing, means = {}, "", {}, _seed_values(claim, cells, column)
    a, b = means.get(claim.a, {}), means.get(claim.b, {})
    effect = seed_difference(a, b, reps.get(claim.a), reps.get(claim.b))
    if claim.metric in RATE_METRICS and a and b:
        counts = [(int(sum(r.sum() for r in reps[c].values())),
                   int(sum(r.size for r in reps[c].values()))) for c in (claim.a, claim.b)]
        effect = clipped(widened(effect, rate_difference(*counts[0], *counts[1])), -1.0, 1.0)
    b_mean = abs(float(np.mean(list(b.values())))) if b else math.nan
    margin = claim.margin_percent / 100 * b_mean if claim.direction == "equal" else math.nan
    size = claim.size_percent / 100 * b_mean if claim.size_percent else math.nan
    return Evidence(effect, {claim.a: len(a), claim.b: len(b)}, cells.old(members),
                    cells.rising(members), margin, size, cells.budgets(members, claim.label),
                    note, missing)


def quantity(claim: Claim) -> str:
    """`setpoint: att RMSE (deg)`, `training return (team), mean over the last 10 % of
    training`."""
    label, unit = UNITS[claim.metric][:2]
    unit = f" ({unit})" if unit and claim.source != "fall" else ""
    if claim.source == "eval":
        return f"{claim.scenario}: {label}{unit}"
    window = f"{100 * convergence.WINDOW:.0f} %"
    if claim.source == "fall":
        return f"{label}: fall from the best {window} window to the last (% of the peak)"
    return f"{label}{unit}, mean over the last {window} of training"


def effect_text(claim: Claim, effect: Interval) -> str:
    """The effect and its interval in the metric's unit (a fall: in pp of the peak)."""
    _, _, scale, digits = UNITS[claim.metric]
    return effect.text(1) if claim.source == "fall" else effect.text(digits, scale)


def verdict_frame(name: str, rows: pd.DataFrame) -> pd.DataFrame:
    """One row per claim about ablation `name` (verdicts.csv), from its results.cell_rows."""
    cells = _Cells.of(rows)
    out = []
    for claim in (c for c in CLAIMS if c.ablation == name):
        found = evidence(claim, cells)
        verdict, reasons = decide(claim, found)
        effect = found.effect
        out.append({
            "ablation": name, "claim": claim.quote, "section": claim.section,
            "contrast": claim.contrast, "quantity": quantity(claim), "paper": claim.paper,
            "direction": claim.direction, "margin": found.margin,
            "claimed": claimed_text(claim, found.margin, found.size),
            "effect": effect.estimate,
            "low": effect.low, "high": effect.high, "effect_text": effect_text(claim, effect),
            "n": effect.n, "method": effect.method,
            "seeds": " / ".join(str(n) for n in found.seeds.values()),
            "reading": claim_reading(claim, found), "verdict": verdict,
            "reasons": ", ".join(reasons), "holds": holds(reasons), "note": found.note})
    return pd.DataFrame(out)


def verdict_text(row) -> str:
    """`**reproduced**`, or `inconclusive (1 seed, old definitions)`."""
    if row["verdict"] != INCONCLUSIVE:
        return f"**{row['verdict']}**"
    return f"inconclusive ({row['reasons']})"


def claimed_text(claim: Claim, margin: float, size: float = math.nan) -> str:
    """What the paper claims for the effect: `< 0`, `> 0`, `> +50` (a size, in the effect's
    unit), `> +8.75 (50 % of accbr)` (a size_percent; `size`: its absolute value), `within
    ±4.1 (10 % of b)`."""
    if claim.direction == "equal":
        size = f"±{margin:.3g}" if not math.isnan(margin) else "±"
        return f"within {size} ({claim.margin_percent:g} % of {claim.label(claim.b)})"
    sign, op = (-1, "<") if claim.direction == "less" else (1, ">")
    if claim.size_percent:
        share = f"{claim.size_percent:g} % of {claim.label(claim.b)}"
        if math.isnan(size):
            return f"{op} {'-' if sign < 0 else '+'}{share}"
        return f"{op} {sign * size * UNITS[claim.metric][2]:+.3g} ({share})"
    bound = f"{sign * claim.size * UNITS[claim.metric][2]:+g}" if claim.size else "0"
    return f"{op} {bound}"


def verdict_table(frame: pd.DataFrame) -> str:
    """The markdown verdict table under an ablation's table."""
    header = ["claim (paper)", "quantity", "paper", "effect [95 % interval]", "claimed",
              "n (method)", "interval alone", "verdict"]
    rows = [[f"{r['claim']} ({r['section']})", f"{r['contrast']}, {r['quantity']}"
             + (f"; {r['note']}" if r["note"] else ""), r["paper"], r["effect_text"],
             r["claimed"], f"{r['n']} ({r['method']})", r["reading"], verdict_text(r)]
            for _, r in frame.iterrows()]
    return markdown(header, rows)


RULES = (f"Verdict rules: the effect is cell a minus cell b over per-seed means (a seed's "
         f"mean over its repetitions; RMSEs and oscillation over survivors only, the crash "
         f"rates beside them), with a 95 % t-interval paired by seed where the cells share 2 "
         f"or more seeds, Welch's t where they share fewer but each has 2 or more, and a "
         f"bootstrap over seed x repetition where a cell has fewer than 2; a crash rate's "
         f"interval is widened to cover Newcombe's score interval of the pooled repetitions "
         f"(seeds that all agree give a t-interval of no width) and cut to the possible "
         f"range, -100 to +100 pp. **inconclusive** "
         f"when a cell has fewer than {MIN_SEEDS} seeds or is under an old task revision, when "
         f"the two cells' seeds were not all trained for the same env steps, when a cell is "
         f"still rising (training return up more than {convergence.RISING_PERCENT:g} % over "
         f"the last {100 * convergence.WINDOW:.0f} % of training; not for a claimed collapse, "
         f"tested as the fall from the best {100 * convergence.WINDOW:.0f} % window to the "
         f"last), or when the interval contains 0 (for a claim of no difference: overlaps "
         f"the margin, a stated % of cell b's mean); **reproduced** when it excludes 0 on the "
         f"claimed side (lies inside the margin); **contradicted** when it excludes 0 on the "
         f"other (lies wholly outside the margin). A claim that a cell fails to fly where the "
         f"other flies (CTBR 'not able to take off', full observations that 'fail' in a MAV's "
         f"failure) is read against a crash rate {100 * FAILS_TO_FLY:.0f} pp above the "
         f"other's instead of 0, and one that a cell fails to track or learn a quantity "
         f"(ACC's load orientation, the local critic's rewards) against a difference of "
         f"{FAILS_TO_TRACK:g} % of the other cell's mean. The compute rows read timings of the "
         f"compute study the same way (reports/compute/compute.md states how they are "
         f"sampled). docs/metrics.md, 'Verdicts'.")


def write_verdicts(name: str, rows: pd.DataFrame, out: Path) -> tuple[list[Path], str]:
    """Write out/VERDICTS_FILE for the claims about ablation `name` (results.cell_rows);
    returns (the files written, the markdown section for its table.md), none without claims."""
    frame = verdict_frame(name, rows)
    if frame.empty:
        return [], ""
    frame.to_csv(Path(out) / VERDICTS_FILE, index=False)
    return [Path(out) / VERDICTS_FILE], (f"\n## Verdicts ({VERDICTS_FILE})\n\n{RULES}\n\n"
                                         + verdict_table(frame))


def held_text(kinds: list[str]) -> str:
    """` What holds the 3 inconclusive rows (a row can name several): a cell still rising (1),
    an interval that does not decide (3).`: HOLDS' kinds counted over the rows' `holds`
    (`rising; interval`; empty for a decided row), in HOLDS' order; empty where none is held."""
    held = [[k for k in str(row).split("; ") if k] for row in kinds]
    found = [k for row in held for k in row]
    if not found:
        return ""
    counts = ", ".join(f"{HOLDS[k]} ({found.count(k)})" for k in HOLDS if k in found)
    return (f" What holds the {sum(1 for row in held if row)} inconclusive rows (a row can name"
            f" several): {counts}.")


def readme_section(reports: Path) -> str:
    """The README's verdict lines, one per claim, from every <ablation>/verdicts.csv and
    compute/verdicts.csv, under a count of the verdicts."""
    header = ["ablation", "claim", "contrast, quantity", "effect [95 % interval]", "claimed",
              "n", "verdict"]
    rows, verdicts, kinds = [], [], []
    for name in [*dict.fromkeys(c.ablation for c in CLAIMS), COMPUTE_FOLDER]:
        path = Path(reports) / name / VERDICTS_FILE
        if not path.exists():
            rows.append([name, "not reported", "—", "—", "—", "—", "—"])
            continue
        for _, r in pd.read_csv(path, keep_default_na=False).iterrows():
            rows.append([name, r["claim"], f"{r['contrast']}, {r['quantity']}",
                         r["effect_text"], r["claimed"], r["n"], verdict_text(r)])
            verdicts.append(r["verdict"])
            kinds.append(r.get("holds", ""))
    counts = ", ".join(f"{verdicts.count(v)} {v}" for v in (REPRODUCED, CONTRADICTED,
                                                              INCONCLUSIVE))
    return (f"{BEGIN}\n{len(verdicts)} claims: {counts}.{held_text(kinds)}\n\n{RULES}\n\n"
            + markdown(header, rows)
            + END)


def write_readme(readme: Path) -> None:
    """Replace the section between BEGIN and END of readme with readme_section."""
    text = Path(readme).read_text()
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{readme}: no verdict section ({BEGIN!r} ... {END!r}) to write")
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    Path(readme).write_text(head + readme_section(Path(readme).parent) + tail)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m multilift.report.verdicts")
    parser.add_argument("--reports", type=Path, default=Path("reports"),
                        help="the folder of README.md and <ablation>/verdicts.csv")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    write_readme(args.reports / "README.md")


if __name__ == "__main__":
    main()
