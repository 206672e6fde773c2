"""The per-scenario evaluation table: a policy beside the baselines and the paper.

`python -m multilift.report.scenarios --out reports/scenarios_gazebo_like.md --policy
<folder>/eval/gazebo_like --baseline geometric=reports/baselines/geometric/gazebo_like ...`
reads each scenario's `summary.json` (written by `python -m multilift.eval`) and writes one
markdown table: our policy's metrics (mean +- std over repetitions), every baseline's RMSEs and
crash rate, and the paper's number. Reads files only (no JAX).
"""

import argparse
import sys
from pathlib import Path

from multilift.report.baselines import parse_baselines, read_summary
from multilift.report.paper import SCENARIO_PAPER
from multilift.report.tables import fmt, markdown

SCENARIO_ORDER = ("setpoint", "hover", "random_goals", "load_mismatch", "failure",
                  "heterogeneous", "figure_eight")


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
    return f"{100 * rate:.0f}%" + (f" ({named})" if rate > 0 and named else "")


def _rmse(summary: dict | None) -> str:
    if summary is None:
        return "not run"
    return (f"{_stat(summary, 'pos_rmse_m')} m / {_stat(summary, 'att_rmse_deg', 1)} deg, "
            f"crash {_crash(summary)}")


def scenario_table(policy: Path, baselines: dict[str, Path]) -> str:
    """The markdown text: provenance lines, then one row per scenario the policy was run on."""
    header = ["scenario", "pos RMSE (m)", "att RMSE (deg)", "final pos (m)", "final att (deg)",
              "time to target (s)", "crash rate", "oscillation (m)",
              *(f"{name} (RMSE pos / att, crash)" for name in baselines), "paper"]
    rows, hardware, reps = [], set(), set()
    for scenario in SCENARIO_ORDER:
        ours = read_summary(policy, scenario)
        if ours is None:
            continue
        hardware.add(str(ours.get("hardware")))
        reps.add(int(ours.get("repetitions", 1)))
        paper = SCENARIO_PAPER.get(scenario)
        rows.append([scenario, _stat(ours, "pos_rmse_m"), _stat(ours, "att_rmse_deg", 1),
                     _stat(ours, "final_pos_m"), _stat(ours, "final_att_deg", 1),
                     _stat(ours, "time_to_target_s", 1), _crash(ours),
                     _stat(ours, "oscillation_m", 3),
                     *(_rmse(read_summary(folder, scenario)) for folder in baselines.values()),
                     paper.text() if paper else "—"])
    if not rows:
        raise ValueError(f"{policy} holds no <scenario>/summary.json")
    lines = [f"Policy evaluations: `{policy}` ({', '.join(map(str, sorted(reps)))} "
             f"repetitions); evaluated on: {'; '.join(sorted(hardware))}.",
             "Baselines: " + ", ".join(f"{n} = `{f}`" for n, f in baselines.items()) + ".",
             "", markdown(header, rows)]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(prog="python -m multilift.report.scenarios")
    parser.add_argument("--out", type=Path, required=True, help="markdown file to write")
    parser.add_argument("--policy", type=Path, required=True,
                        help="a policy's eval/<preset> folder of <scenario>/summary.json")
    parser.add_argument("--baseline", action="append", default=[], metavar="NAME=FOLDER",
                        help="a baseline's folder of <scenario>/summary.json (repeatable)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    baselines = parse_baselines(args.baseline)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(scenario_table(args.policy, baselines))
    print(f"[multilift.report] wrote {args.out}")
    return args.out


if __name__ == "__main__":
    main()
