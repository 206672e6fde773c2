"""`python -m multilift.eval run=<folder> scenario=<name> eval=<preset> repetitions=R seed=S`.

Rebuilds the env from the folder's `config.yaml` and the policy from `policy/` (or the folder
itself), applies the scenario and the perturbation preset (`conf/scenario/`, `conf/eval/`), and
writes `<folder>/eval/<preset>/<scenario>/` (or `out=`): metrics.csv, summary.json,
timeseries.png, one MCAP file per repetition and (`video=true`, where an OpenGL backend exists)
rep0.mp4.
`controller=geometric` or `controller=nmpc` scores a centralized baseline instead, on the same
plant (`run=` then only supplies the task; default the paper task; output
`runs/<controller>/<preset>/<scenario>` unless `out=`). `--help` lists the groups and keys,
`--cfg job` prints the composed config.
"""

import sys
from pathlib import Path

from hydra.errors import HydraException
from omegaconf import OmegaConf

import multilift.quiet  # noqa: F401  (third-party start-up noise off, before jax loads)
from multilift.pipeline.evaluation import compose_eval, configure_eval, evaluate
from multilift.pipeline.layout import CONF_DIR
from multilift.train.run_folder import check_writable

EVAL_GROUPS = ("controller", "eval", "scenario")
HELP_FLAGS = ("--help", "-h")
CFG_FLAGS = ("--cfg", "-c")


def cli_flags(argv: list[str]) -> tuple[str | None, list[str]]:
    """("help" | "job" | None, the overrides): Hydra's --help and --cfg job for this compose
    entry point (anything else that starts with '-' is refused by name)."""
    overrides, flag, rest = [], None, list(argv)
    while rest:
        arg = rest.pop(0)
        if arg in HELP_FLAGS:
            flag = "help"
        elif arg in CFG_FLAGS:
            which = rest.pop(0) if rest else None
            if which != "job":
                raise ValueError(f"{arg} {which or ''}: only `{arg} job` is supported here")
            flag = flag or "job"
        elif arg.startswith("-"):
            raise ValueError(f"unknown flag {arg!r}; allowed: {list(HELP_FLAGS + CFG_FLAGS)}")
        else:
            overrides.append(arg)
    return flag, overrides


def usage(overrides: list[str]) -> str:
    """--help: what the command does, its groups and options, and the composed config."""
    groups = [f"{g}: " + ", ".join(sorted(p.stem for p in (Path(CONF_DIR) / g).glob("*.yaml")))
              for g in EVAL_GROUPS]
    return "\n".join([__doc__.strip(), "", "== Configuration groups ==", *groups, "",
                      "== Config ==", OmegaConf.to_yaml(compose_eval(overrides)[0]).rstrip(), "",
                      "Show the composed config only: python -m multilift.eval [overrides] "
                      "--cfg job"])


def main(argv: list[str] | None = None) -> dict:
    """Evaluate a saved policy on one scenario; returns the summary dict ({} for --help and
    --cfg job, which only print). A configuration error exits with its message."""
    try:
        flag, overrides = cli_flags(sys.argv[1:] if argv is None else argv)
        if flag is not None:
            shown = usage(overrides) if flag == "help" else compose_eval(overrides)[0]
            print(shown if flag == "help" else OmegaConf.to_yaml(shown))
            return {}
        setup = configure_eval(overrides)
        check_writable(setup.out)  # before the rollouts, not after them
    except (ValueError, HydraException) as err:
        raise SystemExit(f"[multilift.eval] configuration error: {err}") from None
    return evaluate(setup)


if __name__ == "__main__":
    main()
