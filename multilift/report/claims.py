"""The paper's claims about each ablation (arXiv 2508.01522), each as a test on our cells.

A claim compares cell `a` with cell `b` on one quantity (`source`): an evaluation metric on a
scenario, averaged over a seed's repetitions (`eval`); a training column averaged over the
last convergence window (`training`, multilift/report/convergence.py); or the fall of a
training column from its peak to the end of training (`fall`, in % of the peak; cell b, whose
fall is as much a maximum over noisy windows, is the control). `direction` says
what the paper finds for a - b: "less" (< 0), "greater" (> 0), or "equal" (|a - b| within
`margin_percent` % of b's mean); a directional claim may state a least size, in the
metric's unit (`size`: a - b beyond +size or -size) or in % of b's mean over seeds
(`size_percent`). multilift/report/verdicts.py turns each into a verdict row.
"""

import dataclasses

from multilift.eval import metrics as m
from multilift.report.results import TEAM_RETURN

SOURCES = ("eval", "training", "fall")
CELL_LABELS = {"history": "H = {}", "team_size": "{} MAVs"}  # how a cell value reads
DIRECTIONS = ("less", "greater", "equal")
# A claim that a cell fails to fly where the other flies: the paper's failures are total (no
# flight finished), so its crash rate must be more than 50 pp above the other's.
FAILS_TO_FLY = 0.5
# A claim that a cell fails to track or to learn a quantity (ACC's load orientation, the local
# critic's rewards) claims a large effect: a - b more than 50 % of b's mean.
FAILS_TO_TRACK = 50.0


@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of the paper about one ablation, and how our cells test it."""

    ablation: str
    quote: str  # the paper's words, shortened with "..."
    section: str  # where the paper says it
    source: str  # one of SOURCES
    metric: str  # a column of the evaluation's or the training's metrics.csv
    a: str
    b: str
    direction: str  # one of DIRECTIONS, for a - b
    paper: str  # the paper's numbers behind the claim
    scenario: str | None = None  # for source "eval"
    margin_percent: float = 0.0  # for direction "equal"
    size: float = 0.0  # "less" / "greater": the least |a - b| claimed, in the metric's unit
    size_percent: float = 0.0  # "less" / "greater": the least |a - b|, in % of b's mean

    def __post_init__(self):
        if self.source not in SOURCES:
            raise ValueError(f"claim source={self.source!r}: allowed {', '.join(SOURCES)}")
        if self.direction not in DIRECTIONS:
            raise ValueError(f"claim direction={self.direction!r}: allowed "
                             f"{', '.join(DIRECTIONS)}")
        if (self.source == "eval") != (self.scenario is not None):
            raise ValueError(f"claim scenario={self.scenario!r}: an eval claim needs a "
                             "scenario, a training or fall claim has none")
        if (self.direction == "equal") != (self.margin_percent > 0):
            raise ValueError(f"claim margin_percent={self.margin_percent}: an 'equal' claim "
                             "needs a margin > 0, others none")
        for key, value in (("size", self.size), ("size_percent", self.size_percent)):
            if value < 0 or (self.direction == "equal" and value):
                raise ValueError(f"claim {key}={value}: a 'less' or 'greater' claim may state "
                                 "a size >= 0, an 'equal' claim none (it has a margin)")
        if self.size and self.size_percent:
            raise ValueError(f"claim size={self.size}, size_percent={self.size_percent}: "
                             "state one of them")

    def label(self, cell: str) -> str:
        """How a cell of this claim's ablation reads: `vel`, `H = 3`, `4 MAVs`."""
        return CELL_LABELS.get(self.ablation, "{}").format(cell)

    @property
    def contrast(self) -> str:
        """`vel - accbr`, `H = 3 - H = 1`."""
        return f"{self.label(self.a)} - {self.label(self.b)}"


_ACTION = "§4.2 Action space, RMSE table"
_VEL = "The RMSE results ... demonstrate that the VEL action space achieves the best " \
       "performance, followed by ACCBR"
_HETEROGENEOUS = "the fully observable policy ... performs worse, exhibiting larger tracking " \
                 "errors"
_FAILURE_COMMANDS = "larger tracking errors for the fully observable policy"
_HISTORY = "including historical observations has little impact on performance"
_HISTORY_SECTION = "Appendix, Performance with different history lengths (test-time reward)"
_HISTORY_CURVES = "Appendix, Performance with different history lengths (training curves)"
_TEAM = "The increased error [4 MAVs], compared to the 3 MAV case"
_CRITIC = "Appendix, Performance without centralized critic (training curves)"
_REWARDS = "the policy with the local critic fails to learn the position and orientation " \
           "rewards effectively"

CLAIMS: tuple[Claim, ...] = (
    Claim("action_space", _VEL, _ACTION, "eval", m.POS_RMSE, "vel", "accbr", "less",
          "0.56 vs 0.64 m", "setpoint"),
    Claim("action_space", _VEL, _ACTION, "eval", m.ATT_RMSE, "vel", "accbr", "less",
          "25.74 vs 33.87 deg", "setpoint"),
    Claim("action_space", "ACC fails to track the load orientation accurately", _ACTION, "eval",
          m.ATT_RMSE, "acc", "accbr", "greater", "87.89 vs 33.87 deg", "setpoint",
          size_percent=FAILS_TO_TRACK),
    Claim("action_space", "the widely used CTBR approach ... fails to learn effectively "
          "(not able to take off)", _ACTION, "eval", m.CRASHED, "ctbr", "accbr", "greater",
          "CTBR: NaN (no flight); ACCBR flies", "setpoint", size=FAILS_TO_FLY),
    Claim("action_space", "while VEL achieves lower RMSE, ... it causes hazardous oscillations. "
          "ACCBR offers more stable hovering", "§4.2 Action space, error time series", "eval",
          m.OSCILLATION, "vel", "accbr", "greater", "time series only", "setpoint"),
    *(Claim("observation", "reveals comparable convergence across all configurations",
            "§4.2 Observation space, training curves", "training", TEAM_RETURN, cell, "full",
            "equal", "training curves only", margin_percent=10.0)
      for cell in ("partial", "augmented")),
    Claim("observation", _HETEROGENEOUS, "Appendix, Heterogeneous agents time series", "eval",
          m.POS_RMSE, "full", "partial", "greater", "0.42 vs 0.28 m (real flights)",
          "heterogeneous"),
    Claim("observation", _HETEROGENEOUS, "Appendix, Heterogeneous agents time series", "eval",
          m.ATT_RMSE, "full", "partial", "greater", "30.08 vs 8.88 deg (real flights)",
          "heterogeneous"),
    Claim("observation", "the fully observable policy fails under these conditions",
          "§4.1 In-flight failure of one MAV", "eval", m.CRASHED, "full", "partial", "greater",
          "partial compensates; full oscillates (real flights)", "failure", size=FAILS_TO_FLY),
    Claim("observation", "the fully observable policy exhibits strong oscillatory behavior, "
          "causing the suspended MAV to repeatedly crash to the ground",
          "Appendix, In-flight failure of one MAV time series", "eval", m.GROUND_CONTACTS,
          "full", "partial", "greater", "time series only", "failure"),
    Claim("observation", _FAILURE_COMMANDS, "Appendix, In-flight failure of one MAV time series",
          "eval", m.POS_RMSE, "full", "partial", "greater", "1.50 vs 0.67 m (real flights)",
          "failure_commands"),
    Claim("observation", _FAILURE_COMMANDS, "Appendix, In-flight failure of one MAV time series",
          "eval", m.ATT_RMSE, "full", "partial", "greater", "73.37 vs 50.31 deg (real flights)",
          "failure_commands"),
    Claim("critic", "the setup with the local critic fails to converge to the same performance "
          "as with the centralized critic", _CRITIC, "training", TEAM_RETURN, "local",
          "centralized", "less", "training curves only"),
    Claim("critic", "and even collapses at the end", _CRITIC, "fall", TEAM_RETURN, "local",
          "centralized", "less", "training curves only"),
    *(Claim("critic", _REWARDS, _CRITIC, "training", reward, "local", "centralized", "less",
            "training curves only", size_percent=FAILS_TO_TRACK)
      for reward in ("reward/pos", "reward/ori")),
    *(Claim("history", _HISTORY, _HISTORY_SECTION, "eval", m.RETURN, h, "1", "equal",
            "bar chart only", "random_goals", 10.0) for h in ("2", "3", "5", "10")),
    # "Figures [training curves] and [test-time reward] show that ...": the curves too.
    *(Claim("history", _HISTORY, _HISTORY_CURVES, "training", TEAM_RETURN, h, "1", "equal",
            "training curves only", margin_percent=10.0) for h in ("2", "3", "5", "10")),
    Claim("team_size", _TEAM, "§4.1 Setpoint tracking", "eval", m.POS_RMSE, "4", "3", "greater",
          "0.92 vs 0.52 m (real flights)", "setpoint"),
    Claim("team_size", _TEAM, "§4.1 Setpoint tracking", "eval", m.ATT_RMSE, "4", "3", "greater",
          "42.67 vs 22.93 deg (real flights)", "setpoint"),
)
