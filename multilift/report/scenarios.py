"""The per-scenario evaluation table: a policy beside the baselines and the paper.

`python -m multilift.report.scenarios --out reports/scenarios_gazebo_like.md --policy
<folder>/eval/gazebo_like --baseline geometric=reports/baselines/geometric/gazebo_like ...`
reads each scenario's `summary.json` and `metrics.csv` (written by `python -m multilift.eval`) and
writes one markdown table: our policy's metrics (mean +- std over repetitions), every baseline's
RMSEs and crash rate, and the paper's number. `--seeds <folder> ...` (the eval/<preset> folders
of every seed of the policy's set, its own included) adds the spread over seeds: each seed's
survivors' mean RMSEs, their mean and 95 % t-interval, and the crash rate over all the seeds'
repetitions. An RMSE is over the whole scenario, so it is the
survivors'; a crashed repetition shows as `crashed at t = x s` (as the paper's tables do). Reads
files only (no JAX).
"""

import argparse
import math
import sys
from pathlib import Path

from multilift.eval import metrics as m
from multilift.markdown import table as markdown
from multilift.report.baselines import parse_baselines, read_summary, repetition_rows
from multilift.report.intervals import t_interval
from multilift.report.paper import SCENARIO_PAPER
from multilift.report.tables import fmt, pooled, rmse_or_crash, survivors_only, value

SCENARIO_ORDER = ("setpoint", "hover", "random_goals", "load_mismatch", "failure",
                  "failure_commands", "heterogeneous", "figure_eight")


def _stat(summary: dict, key: str, digits: int = 2) -> str:
    mean = summary.get(f"eval/{key}")
    if mean is None:
        return "—"
    return fmt(float(mean), float(summary.get(f"eval/{key}_std", 0.0)),
               int(summary.get("repetitions", 1)), digits)


def _crash(summary: dict) -> str:
    rate = float(summary.get("eval/crashed", 0.0))
    causes = summary.get("crash_causes") or []
    named = ", ".join(sorted({str(c).removeprefix("termination/") for c in causes}))
    text = f"{100 * rate:.0f}%" + (f" ({named})" if rate > 0 and named else "")
    contacts = summary.get(m.GROUND_CONTACTS)
    if contacts is not None:
        text += f"; failed MAV on the floor {_stat(summary, m.GROUND_CONTACTS[5:], 1)} times"
    return text


def crash_definition(summary: dict) -> str:
    """What ended a repetition: `eval.terminations` as recorded (older evaluations, which have
    no such key, ended on the training terminations)."""
    return str((summary.get("perturbations") or {}).get("terminations", "training"))


def _rmse(folder: Path, scenario: str) -> str:
    """The survivors' RMSEs and the crashes of one evaluation folder's scenario."""
    runs = survivors_only(repetition_rows(folder, scenario))
    if runs.empty:
        return "not run"
    stats = pooled(runs.assign(cell=scenario), (m.POS_RMSE, m.ATT_RMSE, m.CRASHED, m.CRASH_TIME))
    return rmse_or_crash(*(value(stats, scenario, k) for k in (m.POS_RMSE, m.ATT_RMSE,
                                                                m.CRASHED, m.CRASH_TIME)))


def _over_seeds(folders: list[Path], scenario: str) -> str:
    """The seeds' spread on one scenario: mean [95 % t-interval] over seeds of each seed's
    survivors' mean position / attitude RMSE, and the crash rate over every repetition."""
    runs = [repetition_rows(folder, scenario) for folder in folders]
    if any(r.empty for r in runs):
        return f"not run by every seed ({sum(not r.empty for r in runs)} of {len(runs)})"
    alive = [survivors_only(r) for r in runs]
    pos = [float(a[m.POS_RMSE].mean()) for a in alive]  # NaN: a seed with no survivor
    att = [float(a[m.ATT_RMSE].mean()) for a in alive]
    crashed = sum(float(r[m.CRASHED].fillna(0).sum()) for r in runs)
    total = sum(len(r) for r in runs)
    survived = sum(not math.isnan(x) for x in pos)
    text = (f"{t_interval(pos).text(2, signed=False)} m / "
            f"{t_interval(att).text(1, signed=False)} deg" if survived
            else "no seed has a survivor")
    seeds = "seed" if survived == 1 else "seeds"
    return (f"{text} ({survived} {seeds} with survivors of {len(runs)}; crash rate "
            f"{100 * crashed / total:.0f}% of {total})")


def scenario_table(policy: Path, baselines: dict[str, Path], seeds: list[Path] = ()) -> str:
    """The markdown text: provenance lines, then one row per scenario the policy was run on
    (with `seeds`, the spread over the set's seeds beside it)."""
    header = ["scenario", "pos / att RMSE (whole scenario)", "final pos (m)", "final att (deg)",
              "time to target (s)", "crash rate", "oscillation (m)",
              *(["over seeds: pos / att RMSE, mean [95 % CI]"] if seeds else []),
              *(f"{name} (RMSE pos / att)" for name in baselines), "paper"]
    rows, hardware, reps, definitions = [], set(), set(), set()
    for scenario in SCENARIO_ORDER:
        ours = read_summary(policy, scenario)
        if ours is None:
            continue
        hardware.add(str(ours.get("hardware")))
        reps.add(int(ours.get("repetitions", 1)))
        definitions.add(crash_definition(ours))
        paper = SCENARIO_PAPER.get(scenario)
        rows.append([scenario, _rmse(policy, scenario),
                     _stat(ours, "final_pos_m"), _stat(ours, "final_att_deg", 1),
                     _stat(ours, "time_to_target_s", 1), _crash(ours),
                     _stat(ours, "oscillation_m", 3),
                     *([_over_seeds(list(seeds), scenario)] if seeds else []),
                     *(_rmse(folder, scenario) for folder in baselines.values()),
                     paper.text() if paper else "—"])
    if not rows:
        raise ValueError(f"{policy} holds no <scenario>/summary.json")
    lines = [f"Policy evaluations: `{policy}` ({', '.join(map(str, sorted(reps)))} "
             f"repetitions); evaluated on: {'; '.join(sorted(hardware))}; crash definition "
             f"(eval.terminations): {', '.join(sorted(definitions))}.",
             "Baselines: " + (", ".join(f"{n} = `{f}`" for n, f in baselines.items())
                              or "none") + ".",
             *([f"Seeds of the set ({len(seeds)}): " + ", ".join(f"`{f}`" for f in seeds)
                + "."] if seeds else []),
             "", markdown(header, rows)]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m multilift.report.scenarios")
    parser.add_argument("--out", type=Path, required=True, help="markdown file to write")
    parser.add_argument("--policy", type=Path, required=True,
                        help="a policy's eval/<preset> folder of <scenario>/summary.json")
    parser.add_argument("--baseline", action="append", default=[], metavar="NAME=FOLDER",
                        help="a baseline's folder of <scenario>/summary.json (repeatable)")
    parser.add_argument("--seeds", nargs="+", type=Path, default=[], metavar="FOLDER",
                        help="the eval/<preset> folders of every seed of the policy's set (its "
                             "own included): adds the spread over seeds")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    baselines = parse_baselines(args.baseline)
    missing = [str(f) for f in args.seeds if not Path(f).is_dir()]
    if missing:
        parser.error(f"--seeds: no such folder: {missing}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(scenario_table(args.policy, baselines, args.seeds))
    print(f"[multilift.report] wrote {args.out}")
    return args.out


if __name__ == "__main__":
    main()
