"""Evaluation folders of `python -m multilift.eval` (a policy's or a centralized baseline's).

A folder holds `<scenario>/summary.json` (aggregates, run facts) and `<scenario>/metrics.csv`
(one row per repetition). The reports name baselines as `--baseline NAME=FOLDER`. Reads files
only (no JAX).
"""

import dataclasses
from pathlib import Path

import pandas as pd

from multilift.pipeline import layout
from multilift.report import results
from multilift.report.csv_files import read_csv

PLANT_KEYS = ("perturbations", "scenario_config")  # what must match for numbers to compare


def parse_baselines(items: list[str]) -> dict[str, Path]:
    """`NAME=FOLDER` arguments -> {name: folder}; SystemExit naming a malformed or repeated one."""
    baselines = {}
    for item in items:
        name, sep, folder = item.partition("=")
        if not sep or not name or not folder:
            raise SystemExit(f"--baseline {item!r}: expected NAME=FOLDER")
        if name in baselines:
            raise SystemExit(f"--baseline {item!r}: {name!r} given twice")
        baselines[name] = Path(folder)
    return baselines


def read_summary(folder: Path, scenario: str) -> dict | None:
    """The scenario's summary.json in an evaluation folder, or None if it was not run."""
    return layout.read_json(Path(folder) / scenario / layout.SUMMARY_FILE)


def repetition_rows(folder: Path, scenario: str) -> pd.DataFrame:
    """The scenario's metrics.csv (one row per repetition); empty if it was not run."""
    path = Path(folder) / scenario / layout.METRICS_FILE
    return read_csv(path) if path.exists() else pd.DataFrame()


def team_size(summary: dict) -> int | None:
    """How many MAVs the evaluated team had: the `run=` folder's team, None if unknown."""
    return results.num_mavs(summary.get("run"))


def plant_of(summary: dict) -> dict:
    """The perturbations and scenario settings an evaluation ran under (those it recorded)."""
    return {k: summary[k] for k in PLANT_KEYS if k in summary}


def same_plant(a: dict, b: dict) -> bool:
    """Whether two summaries ran under the same recorded perturbations and scenario settings."""
    return all(a[k] == b[k] for k in PLANT_KEYS if k in a and k in b)


@dataclasses.dataclass(frozen=True)
class Baseline:
    """A baseline's evaluations of some scenarios: rows beside a table's cells."""

    name: str
    folder: Path
    summaries: dict[str, dict]  # scenario -> its summary.json

    @classmethod
    def read(cls, name: str, folder: Path, scenarios) -> "Baseline":
        """The evaluations of those scenarios that `folder` holds."""
        found = {s: read_summary(folder, s) for s in scenarios}
        return cls(name, Path(folder), {s: v for s, v in found.items() if v is not None})

    @property
    def key(self) -> str:
        """Its row's name in a table (`cell` column)."""
        return f"baseline: {self.name}"

    def only(self, scenarios) -> "Baseline":
        """The same baseline with the evaluations of those scenarios alone."""
        return dataclasses.replace(self, summaries={s: v for s, v in self.summaries.items()
                                                    if s in set(scenarios)})

    def hardware(self) -> list[str]:
        """The machines its evaluations ran on, in first-seen order."""
        return list(dict.fromkeys(str(v["hardware"]) for v in self.summaries.values()
                                  if v.get("hardware")))

    def team_sizes(self) -> list[int]:
        """The team sizes its evaluations flew (known ones)."""
        return sorted({n for n in map(team_size, self.summaries.values()) if n is not None})

    def label(self) -> str:
        """`baseline: geometric (N = 3)`: the key and the team it flew."""
        sizes = ", ".join(map(str, self.team_sizes()))
        return self.key + (f" (N = {sizes})" if sizes else "")

    def runs(self, scenario: str) -> pd.DataFrame:
        """Its repetitions of the scenario (metrics.csv rows) under `cell` = key."""
        if scenario not in self.summaries:
            return pd.DataFrame()
        return repetition_rows(self.folder, scenario).assign(cell=self.key)
