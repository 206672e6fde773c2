"""`python -m multilift.eval run=<folder> scenario=<name> eval=<preset> repetitions=R seed=S`.

Rebuilds the env from the folder's `config.yaml` and the policy from `policy/` (or the folder
itself), applies the scenario and the perturbation preset (`conf/scenario/`, `conf/eval/`), and
writes `eval/<scenario>/` (or `out=`): metrics.csv, summary.json, timeseries.png, one MCAP
file per repetition and (`video=true`, where an OpenGL backend exists) rep0.mp4.
`controller=geometric` or `controller=nmpc` scores a centralized baseline instead, on the same
plant (`run=` then only supplies the task; default the paper task; output
`runs/<controller>/<scenario>` unless `out=`).
"""

import dataclasses
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import OmegaConf


def _compose(overrides: list[str]):
    from multilift.run import CONF_DIR

    if GlobalHydra.instance().is_initialized():  # inside a running app (ablation cell, trial)
        return compose(config_name="evaluate", overrides=overrides)
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="evaluate", overrides=overrides)


def configure(overrides: list[str]):
    """(cfg, run folder or None, Controller, nominal task, eval env config, Scenario).

    Raises ValueError naming a bad key."""
    from multilift.envs import env_config
    from multilift.envs.config import TERMINATION_NAMES, Perturbations
    from multilift.eval.controllers import make_controller
    from multilift.eval.harness import Scenario, scenario_env_config, scenario_nominal_config
    from multilift.run import env_config_from
    from multilift.train.config import check_seed

    cfg = _compose(overrides)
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
    scenario = Scenario(**sc)
    pert = OmegaConf.to_container(cfg.eval, resolve=True)
    pert["wind_mean_m_s"] = tuple(pert["wind_mean_m_s"])
    terminations = pert.pop("terminations")
    if terminations not in TERMINATION_NAMES:
        raise ValueError(f"eval.terminations={terminations!r} is not one of "
                         f"{list(TERMINATION_NAMES)}")
    base = env_config_from(OmegaConf.load(folder / "config.yaml")) if folder else env_config()
    base = scenario_nominal_config(base, scenario)
    env_cfg = scenario_env_config(controller.observe(base), scenario, Perturbations(**pert),
                                  terminations)
    return cfg, folder, controller, base, env_cfg, scenario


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
        print(f"[multilift.eval] no OpenGL backend could render (tried MUJOCO_GL or "
              f"{list(GL_BACKENDS)}): no video. Install Mesa's EGL (libegl1, libegl-mesa0) or "
              f"OSMesa (libosmesa6), or pass video=false.", flush=True)
        return
    path = write_video(out, series, env.team_model.mj_model, backend, width=int(cfg.video_width),
                       height=int(cfg.video_height), fps=float(cfg.video_fps))
    print(f"[multilift.eval] video ({backend}): {path}", flush=True)


def main(argv: list[str] | None = None) -> dict:
    """Evaluate a saved policy on one scenario; returns the summary dict."""
    from multilift.train.run_folder import check_writable

    try:
        cfg, folder, controller, base, env_cfg, scenario = configure(
            sys.argv[1:] if argv is None else argv)
        default_out = (folder / "eval" if controller.name == "policy"
                       else Path("runs") / controller.name)
        out = Path(cfg.out) if cfg.out else default_out / scenario.name
        check_writable(out)  # before the rollouts, not after them
    except (ValueError, HydraException) as err:
        raise SystemExit(f"[multilift.eval] configuration error: {err}") from None
    import jax

    from multilift.envs.env import MultiLiftEnv
    from multilift.eval.harness import evaluate_scenario, write_results
    from multilift.hardware import hardware

    env = MultiLiftEnv(env_cfg)
    policy = controller.build(env, base)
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
    shown = ("eval/pos_rmse_m", "eval/att_rmse_deg", "eval/final_pos_m", "eval/final_att_deg",
             "eval/crashed", "eval/time_to_target_s", "eval/oscillation_m")
    print(f"[multilift.eval] {scenario.name} x{cfg.repetitions}: " + ", ".join(
        f"{k.split('/')[1]}={summary[k]:.3f}+-{summary[k + '_std']:.3f}" for k in shown
        if k in summary), flush=True)
    return summary


if __name__ == "__main__":
    main()
