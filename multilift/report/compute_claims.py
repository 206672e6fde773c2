"""The paper's claims about computation and team size, tested on the compute study's timings.

The paper (§4.1, "Setpoint tracking"): "while NMPC's computation time grows exponentially
with agent count, e.g., 174 ms and 267 ms for 5 and 6 agents respectively, our
agent-independent approach maintains constant computation time regardless of team size".
Each claim compares team size `a` with team size `b` on one timing of `compute.json`
(multilift/export/compute.py, `make bench`):
- the policy's decision time per agent (onnxruntime, one thread: the deployment path) is
  timed in interleaved rounds, every team size once per round, so that the machine's drift
  falls on all of them alike. The effect is the mean over rounds of a's round median minus
  b's, with a paired 95 % t-interval over the rounds; "constant" is read as equal within
  MARGIN_PERCENT % of b.
- the NMPC's time per control step is timed over one closed-loop setpoint per team size. The
  effect is the difference of the medians over control steps, with the percentile interval
  of BOOTSTRAP_RESAMPLES resamples of each team's steps; "grows" is read as > 0.
The verdict follows the ablations' rule (multilift/report/verdicts.py): reproduced when the
interval lies on the claimed side (inside the margin), contradicted when it lies on the other
(wholly outside), inconclusive otherwise or with fewer than MIN_ROUNDS rounds. A timing is
a property of the host: the note names it. `python -m multilift.report.compute_claims
[reports/compute]` rewrites verdicts.csv from compute.json without timing anything. Never
imports jax.
"""

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from multilift.report import intervals
from multilift.report.intervals import BOOTSTRAP_RESAMPLES, Interval, t_interval
from multilift.report.verdicts import (
    AGAINST,
    AS_CLAIMED,
    CONTRADICTED,
    INCONCLUSIVE,
    REPRODUCED,
    VERDICTS_FILE,
    holds,
    reading,
    verdict_table,
)

COMPUTE_FILE, COMPUTE_TABLE = "compute.json", "compute.md"  # multilift.export.compute writes
MIN_ROUNDS = 3
MIN_STEPS = 20  # control steps per team size for a bootstrap of the NMPC's median
MARGIN_PERCENT = 10.0  # "constant": within 10 % of the smaller team's time, as history's claim
ROUNDS, STEPS = "rounds", "steps"  # how a timing was sampled (compute.json "samples")
PAIRED_ROUNDS = "paired t over interleaved rounds"
BOOTSTRAP_STEPS = "bootstrap of medians over control steps"

# timing key of compute.json -> (how it reads, how it was sampled, digits of its effect)
TIMINGS = {
    "policy_onnx_ms": ("policy decision time per agent, onnxruntime, one thread (ms)", ROUNDS,
                       3),
    "nmpc_step_ms": ("NMPC time per control step, whole team, median (ms)", STEPS, 1),
}
_SECTION = "§4.1 Setpoint tracking (computation)"
_CONSTANT = ("our agent-independent approach maintains constant computation time regardless "
             "of team size")
_GROWS = "NMPC's computation time grows exponentially with agent count"


@dataclasses.dataclass(frozen=True)
class ComputeClaim:
    """One claim of the paper about computation against team size, and the timing testing it."""

    quote: str
    timing: str  # a key of TIMINGS
    a: int  # team sizes: the effect is a - b
    b: int
    direction: str  # "equal" or "greater"
    paper: str

    def __post_init__(self):
        if self.timing not in TIMINGS:
            raise ValueError(f"compute claim timing={self.timing!r}: allowed "
                             f"{', '.join(TIMINGS)}")
        if self.direction not in ("equal", "greater"):
            raise ValueError(f"compute claim direction={self.direction!r}: allowed equal, "
                             "greater")

    @property
    def contrast(self) -> str:
        return f"{self.a} MAVs - {self.b} MAVs"


COMPUTE_CLAIMS: tuple[ComputeClaim, ...] = (
    *(ComputeClaim(_CONSTANT, "policy_onnx_ms", n, 3, "equal",
                   "6 ms at 100 Hz whatever the team size (Raspberry Pi 5)") for n in (5, 6)),
    ComputeClaim(_GROWS, "nmpc_step_ms", 5, 3, "greater", "78 -> 174 ms (Raspberry Pi 5)"),
    ComputeClaim(_GROWS, "nmpc_step_ms", 6, 3, "greater", "78 -> 267 ms (Raspberry Pi 5)"),
)


def round_difference(a, b) -> Interval:
    """Mean over rounds of a's minus b's per-round timing [R], paired 95 % t-interval."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size != b.size:
        raise ValueError(f"{a.size} rounds against {b.size}: rounds pair only when equal")
    found = t_interval(a - b)
    return dataclasses.replace(found, n=f"{a.size} round pairs", method=PAIRED_ROUNDS)


def median_difference(a, b) -> Interval:
    """intervals.median_difference of two teams' control-step times [steps]."""
    found = intervals.median_difference(a, b)
    return dataclasses.replace(found, n=f"{len(a)} + {len(b)} control steps",
                               method=BOOTSTRAP_STEPS)


def _samples(study: dict, timing: str, n: int) -> list[float]:
    return study.get("samples", {}).get(str(n), {}).get(timing, [])


def claim_row(claim: ComputeClaim, study: dict) -> dict:
    """The verdict row (verdicts.csv's columns) of one claim from compute.json's content."""
    label, sampled, digits = TIMINGS[claim.timing]
    a, b = _samples(study, claim.timing, claim.a), _samples(study, claim.timing, claim.b)
    reasons = []
    if not a or not b:
        effect = Interval(math.nan, n="no samples")
        reasons.append("not timed: " + ", ".join(
            f"{n} MAVs" for n, s in ((claim.a, a), (claim.b, b)) if not s))
    elif sampled == ROUNDS:
        effect = round_difference(a, b)
        if len(a) < MIN_ROUNDS:
            reasons.append(f"{len(a)} rounds")
    else:
        effect = median_difference(a, b)
        if min(len(a), len(b)) < MIN_STEPS:
            reasons.append(f"{min(len(a), len(b))} control steps")
    b_level = float(np.median(b)) if b else math.nan
    margin = MARGIN_PERCENT / 100 * b_level if claim.direction == "equal" else math.nan
    said = reading(claim.direction, effect, margin)
    if said not in (AS_CLAIMED, AGAINST) and effect.bounded:
        reasons.append(f"interval: {said}")
    verdict = INCONCLUSIVE if reasons else (REPRODUCED if said == AS_CLAIMED else CONTRADICTED)
    claimed = (f"within ±{margin:.3g} ({MARGIN_PERCENT:g} % of {claim.b} MAVs)"
               if claim.direction == "equal" else "> 0")
    return {"ablation": "compute", "claim": claim.quote, "section": _SECTION,
            "contrast": claim.contrast, "quantity": label, "paper": claim.paper,
            "direction": claim.direction, "margin": margin, "claimed": claimed,
            "effect": effect.estimate, "low": effect.low, "high": effect.high,
            "effect_text": effect.text(digits), "n": effect.n, "method": effect.method,
            "seeds": "", "reading": said, "verdict": verdict, "reasons": ", ".join(reasons),
            "holds": holds(reasons),
            "note": f"timed on {study.get('hardware', 'hardware not recorded')}"}


def verdict_frame(study: dict) -> pd.DataFrame:
    """One row per compute claim."""
    return pd.DataFrame([claim_row(c, study) for c in COMPUTE_CLAIMS])


def write_verdicts(folder: Path) -> Path:
    """Write verdicts.csv into `folder` and the verdict table under its compute.md, from its
    compute.json; returns the csv's path."""
    folder = Path(folder)
    path = folder / COMPUTE_FILE
    if not path.exists():
        raise SystemExit(f"{path}: no compute study (run `make bench`)")
    frame = verdict_frame(json.loads(path.read_text()))
    frame.to_csv(folder / VERDICTS_FILE, index=False)
    table = folder / COMPUTE_TABLE
    head = table.read_text().split(VERDICTS_HEADING)[0].rstrip() if table.exists() else ""
    table.write_text(f"{head}\n\n{VERDICTS_HEADING}\n\n{RULES}\n\n" + verdict_table(frame) + "\n")
    return folder / VERDICTS_FILE


VERDICTS_HEADING = f"## Verdicts ({VERDICTS_FILE})"
RULES = (f"Verdict rules: the policy's decision time is timed in interleaved rounds (every "
         f"team size once a round); its effect is the mean over rounds of the difference of "
         f"the round medians, with a paired 95 % t-interval over rounds, and 'constant' reads "
         f"as within {MARGIN_PERCENT:g} % of the smaller team's time. The NMPC's effect is the "
         f"difference of its medians over closed-loop control steps, with a 95 % bootstrap "
         f"interval ({BOOTSTRAP_RESAMPLES} resamples of each team's steps of one closed-loop "
         f"flight: the spread between runs is not in it), and 'grows' reads "
         f"as > 0 (the exponential shape is not tested). **reproduced** when the interval lies "
         f"on the claimed side (inside the margin), **contradicted** when it lies on the other "
         f"(wholly outside), else **inconclusive**, as with fewer than {MIN_ROUNDS} rounds or "
         f"{MIN_STEPS} control steps. "
         f"Timings belong to the host that made them (note).")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m multilift.report.compute_claims")
    parser.add_argument("folder", type=Path, nargs="?", default=Path("reports/compute"),
                        help=f"the folder of {COMPUTE_FILE}")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    print(f"[multilift.report] wrote {write_verdicts(args.folder)}")


if __name__ == "__main__":
    main()
