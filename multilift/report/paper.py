"""The paper's numbers for each ablation cell (arXiv 2508.01522; docs/metrics.md), beside ours."""

import dataclasses


@dataclasses.dataclass(frozen=True)
class PaperResult:
    """One reported result of a cell on a scenario: RMSEs where given, else only a note."""

    scenario: str
    pos_rmse_m: float | None = None
    att_rmse_deg: float | None = None
    note: str = ""

    def text(self) -> str:
        """`0.64 m / 33.87 deg (note)`, or the note alone."""
        rmse = (f"{self.pos_rmse_m:.2f} m / {self.att_rmse_deg:.2f} deg"
                if self.pos_rmse_m is not None else "")
        if rmse and self.note:
            return f"{rmse} ({self.note})"
        return rmse or self.note


# Where the paper's numbers come from, per ablation (shown under each table).
SOURCE = {
    "action_space": "Gazebo, 10 runs per policy, setpoint, same training budget",
    "observation": "real flights (heterogeneous team, in-flight failure); training curves",
    "critic": "training curves; the setpoint number is the paper's (centralized) real flight",
    "history": "training curves and a test-time reward chart only (no RMSE)",
    "team_size": "real flights, setpoint (3 and 4 MAVs)",
}

# The in-flight failure (paper appendix): both policies fly on after it; the RMSEs are given for
# the variant with commands after the failure (attitude at 15 s, position at 25 s).
_FAILURE_PARTIAL = "real flight: compensates, tracks 5 DoF"
_FAILURE_FULL = "real flight: strong oscillation, the hanging MAV repeatedly hits the ground"

PAPER: dict[str, dict[str, tuple[PaperResult, ...]]] = {
    "action_space": {
        "accbr": (PaperResult("setpoint", 0.64, 33.87),),
        "ctbr": (PaperResult("setpoint", note="cannot take off"),),
        "acc": (PaperResult("setpoint", 0.54, 87.89),),
        "vel": (PaperResult("setpoint", 0.56, 25.74, "hazardous oscillation"),),
    },
    "observation": {
        "full": (PaperResult("heterogeneous", 0.42, 30.08),
                 PaperResult("failure", note=_FAILURE_FULL),
                 PaperResult("failure_commands", 1.50, 73.37, _FAILURE_FULL)),
        "partial": (PaperResult("heterogeneous", 0.28, 8.88),
                    PaperResult("failure", note=_FAILURE_PARTIAL),
                    PaperResult("failure_commands", 0.67, 50.31, _FAILURE_PARTIAL),
                    PaperResult("figure_eight", 0.82, 18.22),
                    PaperResult("setpoint", 0.52, 22.93, "real flight")),
    },
    "critic": {
        "centralized": (PaperResult("setpoint", 0.52, 22.93, "real flight, the paper's critic"),),
    },
    "team_size": {
        "3": (PaperResult("setpoint", 0.52, 22.93),),
        "4": (PaperResult("setpoint", 0.92, 42.67),),
    },
}


def paper_result(ablation: str, cell: str, scenario: str) -> PaperResult | None:
    """The paper's result for this cell and scenario, if it reports one."""
    found = [r for r in PAPER.get(ablation, {}).get(str(cell), ()) if r.scenario == scenario]
    return found[0] if found else None


# The paper's result per evaluation scenario for its (partial-observation, ACCBR) policy,
# beside which `multilift.report.scenarios` puts ours and the baselines'.
SCENARIO_PAPER: dict[str, PaperResult] = {
    "setpoint": PaperResult("setpoint", 0.52, 22.93,
                            "real flight; NMPC 0.45 / 16.24; final 0.04 m / 5.78 deg; "
                            "time to target 8.36 s (NMPC 6.84)"),
    "load_mismatch": PaperResult("load_mismatch", 0.63, 26.93, "vs 0.60 / 26.49 nominal"),
    "failure": PaperResult("failure", note="no RMSE given; " + _FAILURE_PARTIAL),
    "failure_commands": PaperResult("failure_commands", 0.67, 50.31,
                                    f"{_FAILURE_PARTIAL}; full-obs 1.50 / 73.37"),
    "heterogeneous": PaperResult("heterogeneous", 0.28, 8.88, "full-obs 0.42 / 30.08"),
    "figure_eight": PaperResult("figure_eight", 0.82, 18.22, "NMPC 0.10 / 4.80"),
}
