"""One scenario evaluation: a policy (or a baseline) on a perturbed plant, into its folder.

`configure_eval` composes `conf/evaluate.yaml` (the `controller`, `eval` and `scenario` groups)
and validates it into an `EvalSetup`, naming a bad key; `evaluate` runs it and returns the
summary; `evaluate_run` scores a run folder's policy on one scenario under one preset (what
ablation cells and tuning trials do). The folder (default `<run>/eval/<preset>/<scenario>`)
gets metrics.csv, summary.json, timeseries.csv and .png, optionally one MCAP file per
repetition and rep0.mp4.
"""

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import jax
from hydra import compose, initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from omegaconf import DictConfig, OmegaConf, open_dict

from multilift.config_types import check_value, typed_config
from multilift.console import exec_children_only, say
from multilift.envs import env_config
from multilift.envs.config import EnvConfig, Perturbations
from multilift.envs.env import MultiLiftEnv
from multilift.envs.variants import check_variant
from multilift.eval import metrics as m
from multilift.eval.controllers import Controller, make_controller
from multilift.eval.harness import (
    Scenario,
    evaluate_scenario,
    evaluate_scenario_policies,
    scenario_env_config,
    scenario_nominal_config,
    write_results,
    write_video,
)
from multilift.eval.video import GL_BACKENDS, find_gl_backend
from multilift.hardware import hardware
from multilift.pipeline.config import env_config_from, plain
from multilift.pipeline.layout import CONF_DIR, CONFIG_FILE, NETWORK_FILE, POLICY_DIR, eval_dir
from multilift.train.config import check_seed
from multilift.train.run_folder import check_writable


def compose_eval(overrides: Sequence[str] = (), **values) -> tuple[DictConfig, str]:
    """The composed `evaluate` config and `preset`, the name of the chosen `eval` option.

    `overrides` are Hydra overrides (group choices such as `scenario=hover`); `values` are
    merged into the result as plain keys (`run=Path(...)`, `scenario={"duration_s": 5.0}`),
    so no value needs quoting for Hydra's override grammar."""
    def composed():
        cfg = compose(config_name="evaluate", overrides=list(overrides),
                      return_hydra_config=True)
        preset = cfg.hydra.runtime.choices["eval"]
        with open_dict(cfg):
            del cfg["hydra"]
        return cfg, preset

    if GlobalHydra.instance().is_initialized():  # inside a running app (ablation cell, trial)
        cfg, preset = composed()
    else:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg, preset = composed()
    plain_values = {k: str(v) if isinstance(v, Path) else v for k, v in values.items()}
    return OmegaConf.merge(cfg, plain_values), preset


class EvalSetup(NamedTuple):
    """One validated evaluation: config, run folder (or None), controller, nominal task, the
    perturbed env config, scenario, preset name and output folder."""

    cfg: DictConfig
    folder: Path | None
    controller: Controller
    base: EnvConfig
    env_cfg: EnvConfig
    scenario: Scenario
    preset: str
    out: Path


def default_out(folder: Path | None, controller: str, preset: str, scenario: str) -> Path:
    """`<run>/eval/<preset>/<scenario>` for a policy (as an ablation cell lays it out),
    `runs/<controller>/<preset>/<scenario>` for a baseline."""
    if controller == "policy":
        return eval_dir(folder, preset, scenario)
    return Path("runs") / controller / preset / scenario


def _check_values(cfg: DictConfig) -> None:
    """The evaluation's own keys (seed, repetitions, video and MCAP settings), by name."""
    check_seed("seed", cfg.seed)
    for key, hint in (("repetitions", int), ("video_width", int), ("video_height", int),
                      ("video_fps", float), ("mcap", bool), ("video", bool)):
        check_value(key, cfg[key], hint)
    if int(cfg.repetitions) < 1:
        raise ValueError(f"repetitions={cfg.repetitions} must be >= 1")
    for key in ("video_width", "video_height", "video_fps"):
        if not cfg[key] > 0:
            raise ValueError(f"{key}={cfg[key]!r} must be > 0")


def scenario_from(cfg: DictConfig) -> Scenario:
    """The validated Scenario of a composed `evaluate` config."""
    return typed_config(Scenario, plain(cfg.scenario), "scenario")


def perturbations_from(cfg: DictConfig) -> tuple[Perturbations, str]:
    """The preset's Perturbations and its termination set."""
    pert = plain(cfg.eval)
    terminations = pert.pop("terminations")
    check_value("eval.terminations", terminations, str)
    check_variant("terminations", terminations, "eval.terminations")
    return typed_config(Perturbations, pert, "eval"), terminations


def configure_eval(overrides: Sequence[str] = (), **values) -> EvalSetup:
    """Compose (compose_eval) and validate one evaluation; raises ValueError naming a bad key."""
    cfg, preset = compose_eval(overrides, **values)
    folder = None if OmegaConf.is_missing(cfg, "run") else Path(cfg.run)
    policy_dir = folder and (folder / POLICY_DIR if (folder / POLICY_DIR / NETWORK_FILE).exists()
                             else folder)
    controller = make_controller(plain(cfg.controller), policy_dir)
    if folder is None and controller.needs_run:
        raise ValueError("run=<run or policy folder> is required")
    if folder is not None and (not (folder / CONFIG_FILE).exists() or (
            controller.needs_run and not (policy_dir / NETWORK_FILE).exists())):
        raise ValueError(f"run={str(folder)!r} holds no {CONFIG_FILE} and "
                         f"{POLICY_DIR}/{NETWORK_FILE}")
    _check_values(cfg)
    scenario = scenario_from(cfg)
    perturbations, terminations = perturbations_from(cfg)
    base = env_config_from(OmegaConf.load(folder / CONFIG_FILE)) if folder else env_config()
    base = scenario_nominal_config(base, scenario)
    env_cfg = scenario_env_config(controller.observe(base), scenario, perturbations,
                                  terminations)
    out = Path(cfg.out) if cfg.out else default_out(folder, controller.name, preset,
                                                     scenario.name)
    return EvalSetup(cfg, folder, controller, base, env_cfg, scenario, preset, out)


SHOWN = (m.POS_RMSE, m.ATT_RMSE, m.FINAL_POS, m.FINAL_ATT, m.CRASHED, m.TIME_TO_TARGET,
         m.OSCILLATION)
# What an undefined mean (no repetition has a finite value) means, per metric.
UNDEFINED = {m.TIME_TO_TARGET: "never reached"}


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


def _video(out: Path, series: dict, env: MultiLiftEnv, cfg: DictConfig) -> None:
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


def evaluate(setup: EvalSetup) -> dict:
    """Run one validated evaluation into setup.out; returns its summary (summary.json).

    The output folder is checked writable before the rollouts (RunFolderError)."""
    check_writable(setup.out)
    env = MultiLiftEnv(setup.env_cfg)
    return _run_one(setup, env, setup.controller.build(env, setup.base))


def _run_one(setup: EvalSetup, env: MultiLiftEnv, policy) -> dict:
    """Roll out and write one evaluation; its summary."""
    cfg, scenario = setup.cfg, setup.scenario
    say(f"[multilift.eval] {scenario.name}: compiling and running {cfg.repetitions} "
        f"repetitions under eval={setup.preset} ...")
    series, rows = evaluate_scenario(env, policy, scenario, int(cfg.repetitions), int(cfg.seed))
    return _write(setup, env, policy, series, rows)


def _write(setup: EvalSetup, env: MultiLiftEnv, policy, series: dict, rows: list[dict]) -> dict:
    """One evaluation's files (write_results, the video) and its result line; its summary."""
    cfg, scenario = setup.cfg, setup.scenario
    meta = {"run": str(setup.folder), "repetitions": int(cfg.repetitions), "seed": int(cfg.seed),
            "controller": plain(cfg.controller), "scenario_config": _changed_fields(scenario),
            "perturbations": plain(cfg.eval), "hardware": hardware(), "jax": jax.__version__}
    if hasattr(policy, "summary"):  # e.g. the NMPC's solve times, iterations and fallbacks
        meta["controller_stats"] = policy.summary()
    summary = write_results(setup.out, scenario, series, rows, meta, mcap=bool(cfg.mcap))
    if cfg.video:
        _video(setup.out, series, env, cfg)
    say(result_line(f"{scenario.name} x{cfg.repetitions}", summary))
    return summary


def _batch_key(setup: EvalSetup) -> tuple:
    """What evaluations must share to run as one program: the env, the scenario, the
    repetitions and their seed, and the controller (a policy: then also one network)."""
    cfg = setup.cfg
    return (setup.env_cfg, setup.scenario, int(cfg.repetitions), int(cfg.seed),
            plain(cfg.controller))


def evaluate_batch(setups: Sequence[EvalSetup]) -> list[dict]:
    """Run validated evaluations, those of one env, scenario, repetitions, seed and network
    (e.g. the seeds of one ablation cell) as one compiled rollout, each into its own folder;
    returns their summaries in the given order. Each result equals `evaluate(setup)`'s to
    rounding. Every output folder is checked writable before any rollout."""
    for setup in setups:
        check_writable(setup.out)
    groups: list[tuple[tuple, list[int]]] = []  # by equality: configs hold dicts (unhashable)
    for i, setup in enumerate(setups):
        key = _batch_key(setup)
        match = next((members for k, members in groups if k == key), None)
        if match is None:
            groups.append((key, [i]))
        else:
            match.append(i)
    summaries: list[dict | None] = [None] * len(setups)
    for _, members in groups:
        first = setups[members[0]]
        reps, seed = int(first.cfg.repetitions), int(first.cfg.seed)
        env = MultiLiftEnv(first.env_cfg)
        policies = [setups[i].controller.build(env, setups[i].base) for i in members]
        one_network = len({id(getattr(p, "apply", p)) for p in policies}) == 1
        if first.controller.name != "policy" or len(members) == 1 or not one_network:
            for i, policy in zip(members, policies, strict=True):
                summaries[i] = _run_one(setups[i], env, policy)
            continue
        say(f"[multilift.eval] {first.scenario.name}: compiling and running {reps} "
            f"repetitions of {len(members)} policies as one program under "
            f"eval={first.preset} ...")
        results = evaluate_scenario_policies(env, policies, first.scenario, reps, seed)
        for i, policy, (series, rows) in zip(members, policies, results, strict=True):
            summaries[i] = _write(setups[i], env, policy, series, rows)
    return summaries


def run_values(scenario: str, preset: str, duration_s: float | None = None,
               **values) -> tuple[list[str], dict]:
    """configure_eval's (overrides, values) of one run's evaluation on a scenario under a
    preset for duration_s (None: the scenario's own)."""
    if duration_s is not None:
        values["scenario"] = {"duration_s": duration_s}
    return [f"scenario={scenario}", f"eval={preset}"], values


def evaluate_run(run_dir: Path, scenario: str, preset: str, duration_s: float | None = None,
                 **values) -> dict:
    """Score the policy of run_dir on one scenario (conf/scenario/) under one preset
    (conf/eval/), for `duration_s` (None: the scenario's own); `values` set other keys of
    conf/evaluate.yaml (repetitions, seed, mcap, video, out). ValueError names a bad key."""
    overrides, values = run_values(scenario, preset, duration_s, **values)
    return evaluate(configure_eval(overrides, run=run_dir, **values))
