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

import dataclasses
import math
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import OmegaConf, open_dict

import multilift.quiet  # noqa: F401  (third-party start-up noise off, before jax loads)
from multilift.console import exec_children_only, say


def _compose(overrides: list[str]):
    """The composed `evaluate` config, plus `preset`: the name of the chosen `eval` option."""
    from multilift.run import CONF_DIR

    def composed():
        cfg = compose(config_name="evaluate", overrides=overrides, return_hydra_config=True)
        preset = cfg.hydra.runtime.choices["eval"]
        with open_dict(cfg):
            del cfg["hydra"]
        return cfg, preset

    if GlobalHydra.instance().is_initialized():  # inside a running app (ablation cell, trial)
        return composed()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return composed()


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
    from multilift.run import CONF_DIR

    groups = [f"{g}: " + ", ".join(sorted(p.stem for p in (Path(CONF_DIR) / g).glob("*.yaml")))
              for g in EVAL_GROUPS]
    return "\n".join([__doc__.strip(), "", "== Configuration groups ==", *groups, "",
                      "== Config ==", OmegaConf.to_yaml(_compose(overrides)[0]).rstrip(), "",
                      "Show the composed config only: python -m multilift.eval [overrides] "
                      "--cfg job"])


def configure(overrides: list[str]):
    """(cfg, run folder or None, Controller, nominal task, eval env config, Scenario, preset).

    `preset` names the `eval=` option. Raises ValueError naming a bad key."""
    from multilift.config_types import check_fields, check_value
    from multilift.envs import env_config
    from multilift.envs.config import TERMINATION_NAMES, Perturbations
    from multilift.eval.controllers import make_controller
    from multilift.eval.harness import Scenario, scenario_env_config, scenario_nominal_config
    from multilift.run import env_config_from
    from multilift.train.config import check_seed

    cfg, preset = _compose(overrides)
    folder = None if OmegaConf.is_missing(cfg, "run") else Path(cfg.run)
    policy_dir = folder and (folder / "policy" if (folder / "policy" / "network.json").exists()
                             else folder)
    controller = make_controller(OmegaConf.to_container(cfg.controller, resolve=True), policy_dir)
    if folder is None and controller.needs_run:
        raise ValueError("run=<run or policy folder> is required")
    if folder is not None and (not (folder / "config.yaml").exists() or (
            controller.needs_run and not (policy_dir / "network.json").exists())):
        raise ValueError(f"run={str(folder)!r} holds no config.yaml and policy/network.json")
    check_seed("seed", cfg.seed)
    for key, hint in (("repetitions", int), ("video_width", int), ("video_height", int),
                      ("video_fps", float), ("mcap", bool), ("video", bool)):
        check_value(key, cfg[key], hint)
    if int(cfg.repetitions) < 1:
        raise ValueError(f"repetitions={cfg.repetitions} must be >= 1")
    for key in ("video_width", "video_height", "video_fps"):
        if not cfg[key] > 0:
            raise ValueError(f"{key}={cfg[key]!r} must be > 0")
    sc = OmegaConf.to_container(cfg.scenario, resolve=True)
    allowed = {f.name for f in dataclasses.fields(Scenario)}
    if set(sc) - allowed:
        raise ValueError(f"unknown scenario key(s) {sorted(set(sc) - allowed)}; allowed: "
                         f"{sorted(allowed)}")
    check_fields("scenario.", Scenario, sc)
    scenario = Scenario(**sc)
    pert = OmegaConf.to_container(cfg.eval, resolve=True)
    check_fields("eval.", Perturbations, pert)
    pert["wind_mean_m_s"] = tuple(pert["wind_mean_m_s"])
    terminations = pert.pop("terminations")
    if terminations not in TERMINATION_NAMES:
        raise ValueError(f"eval.terminations={terminations!r} is not one of "
                         f"{list(TERMINATION_NAMES)}")
    base = env_config_from(OmegaConf.load(folder / "config.yaml")) if folder else env_config()
    base = scenario_nominal_config(base, scenario)
    env_cfg = scenario_env_config(controller.observe(base), scenario, Perturbations(**pert),
                                  terminations)
    return cfg, folder, controller, base, env_cfg, scenario, preset


def default_out(folder: Path | None, controller: str, preset: str, scenario: str) -> Path:
    """`<run>/eval/<preset>/<scenario>` for a policy (as an ablation cell lays it out),
    `runs/<controller>/<preset>/<scenario>` for a baseline."""
    from multilift.ablation.layout import eval_dir

    if controller == "policy":
        return eval_dir(folder, preset, scenario)
    return Path("runs") / controller / preset / scenario


SHOWN = ("eval/pos_rmse_m", "eval/att_rmse_deg", "eval/final_pos_m", "eval/final_att_deg",
         "eval/crashed", "eval/time_to_target_s", "eval/oscillation_m")
# What an undefined mean (no repetition has a finite value) means, per metric.
UNDEFINED = {"eval/time_to_target_s": "never reached"}


def result_line(title: str, summary: dict) -> str:
    """`<title>: pos_rmse_m=0.123+-0.045, ...` of a scenario summary (means +- std); a metric
    with no finite value says why (`time_to_target_s=never reached`) instead of nan+-nan."""
    def shown(key):
        mean, std = summary[key], summary.get(key + "_std", float("nan"))
        if math.isnan(mean):
            return UNDEFINED.get(key, "n/a (every repetition crashed)")
        return f"{mean:.3f}" if math.isnan(std) else f"{mean:.3f}+-{std:.3f}"

    return f"[multilift.eval] {title}: " + ", ".join(
        f"{k.split('/')[1]}={shown(k)}" for k in SHOWN if k in summary)


def _changed_fields(obj) -> dict:
    """Fields of a dataclass that differ from their defaults (what a config file set)."""
    def default(f):
        return f.default_factory() if f.default is dataclasses.MISSING else f.default

    return {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
            or getattr(obj, f.name) != default(f)}


def _video(out: Path, series: dict, env, cfg) -> None:
    from multilift.eval.harness import write_video
    from multilift.eval.video import GL_BACKENDS, find_gl_backend

    backend = find_gl_backend()
    if backend is None:
        say(f"[multilift.eval] no OpenGL backend could render (tried MUJOCO_GL or "
            f"{list(GL_BACKENDS)}): no video. Install Mesa's EGL (libegl1, libegl-mesa0) or "
            f"OSMesa (libosmesa6), or pass video=false.")
        return
    with exec_children_only():  # the ffmpeg encoder runs as a subprocess
        path = write_video(out, series, env.team_model.mj_model, backend,
                           width=int(cfg.video_width), height=int(cfg.video_height),
                           fps=float(cfg.video_fps))
    say(f"[multilift.eval] video ({backend}): {path}")


def main(argv: list[str] | None = None) -> dict:
    """Evaluate a saved policy on one scenario; returns the summary dict ({} for --help and
    --cfg job, which only print)."""
    from multilift.train.run_folder import check_writable

    try:
        flag, overrides = cli_flags(sys.argv[1:] if argv is None else argv)
        if flag is not None:
            print(usage(overrides) if flag == "help" else OmegaConf.to_yaml(_compose(overrides)[0]))
            return {}
        cfg, folder, controller, base, env_cfg, scenario, preset_name = configure(overrides)
        out = Path(cfg.out) if cfg.out else default_out(folder, controller.name, preset_name,
                                                         scenario.name)
        check_writable(out)  # before the rollouts, not after them
    except (ValueError, HydraException) as err:
        raise SystemExit(f"[multilift.eval] configuration error: {err}") from None
    import jax

    from multilift.envs.env import MultiLiftEnv
    from multilift.eval.harness import evaluate_scenario, write_results
    from multilift.hardware import hardware

    env = MultiLiftEnv(env_cfg)
    policy = controller.build(env, base)
    say(f"[multilift.eval] {scenario.name}: compiling and running {cfg.repetitions} "
        f"repetitions under eval={preset_name} ...")
    series, rows = evaluate_scenario(env, policy, scenario, int(cfg.repetitions), int(cfg.seed))
    preset = OmegaConf.to_container(cfg.eval, resolve=True)
    meta = {"run": str(folder), "repetitions": int(cfg.repetitions), "seed": int(cfg.seed),
            "controller": OmegaConf.to_container(cfg.controller, resolve=True),
            "scenario_config": _changed_fields(scenario), "perturbations": preset,
            "hardware": hardware(), "jax": jax.__version__}
    if hasattr(policy, "summary"):  # e.g. the NMPC's solve times, iterations and fallbacks
        meta["controller_stats"] = policy.summary()
    summary = write_results(out, scenario, series, rows, meta, mcap=bool(cfg.mcap))
    if cfg.video:
        _video(out, series, env, cfg)
    say(result_line(f"{scenario.name} x{cfg.repetitions}", summary))
    return summary


if __name__ == "__main__":
    main()
