"""`python -m multilift.eval run=<folder> scenario=<name> eval=<preset> repetitions=R seed=S`.

Rebuilds the env from the folder's `config.yaml` and the policy from `policy/` (or the folder
itself), applies the scenario and the perturbation preset (`conf/scenario/`, `conf/eval/`), and
writes `eval/<scenario>/` (or `out=`): metrics.csv, summary.json, timeseries.png and one MCAP
file per repetition.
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

    if GlobalHydra.instance().is_initialized():  # inside a running app (an ablation cell)
        return compose(config_name="evaluate", overrides=overrides)
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="evaluate", overrides=overrides)


def configure(overrides: list[str]):
    """(cfg, policy folder, env config, Scenario); ValueError names a bad key."""
    from multilift.envs.config import Perturbations
    from multilift.eval.harness import Scenario, scenario_env_config
    from multilift.run import env_config_from

    cfg = _compose(overrides)
    if OmegaConf.is_missing(cfg, "run"):
        raise ValueError("run=<run or policy folder> is required")
    folder = Path(cfg.run)
    policy_dir = folder / "policy" if (folder / "policy" / "network.json").exists() else folder
    if not (policy_dir / "network.json").exists() or not (folder / "config.yaml").exists():
        raise ValueError(f"run={str(folder)!r} holds no config.yaml and policy/network.json")
    if int(cfg.repetitions) < 1:
        raise ValueError(f"repetitions={cfg.repetitions} must be >= 1")
    sc = OmegaConf.to_container(cfg.scenario, resolve=True)
    allowed = {f.name for f in dataclasses.fields(Scenario)}
    if set(sc) - allowed:
        raise ValueError(f"unknown scenario key(s) {sorted(set(sc) - allowed)}; allowed: "
                         f"{sorted(allowed)}")
    scenario = Scenario(**sc)
    pert = OmegaConf.to_container(cfg.eval, resolve=True)
    pert["wind_mean_m_s"] = tuple(pert["wind_mean_m_s"])
    base = env_config_from(OmegaConf.load(folder / "config.yaml"))
    env_cfg = scenario_env_config(base, scenario, Perturbations(**pert))
    return cfg, folder, policy_dir, env_cfg, scenario


def main(argv: list[str] | None = None) -> dict:
    """Evaluate a saved policy on one scenario; returns the summary dict."""
    try:
        cfg, folder, policy_dir, env_cfg, scenario = configure(
            sys.argv[1:] if argv is None else argv)
    except (ValueError, HydraException) as err:
        raise SystemExit(f"[multilift.eval] configuration error: {err}") from None
    import jax

    from multilift.envs.env import MultiLiftEnv
    from multilift.eval.harness import evaluate_scenario, write_results
    from multilift.hardware import hardware
    from multilift.train.checkpoint import load_policy

    env = MultiLiftEnv(env_cfg)
    policy = load_policy(policy_dir)
    series, rows = evaluate_scenario(env, policy, scenario, int(cfg.repetitions), int(cfg.seed))
    out = Path(cfg.out) if cfg.out else folder / "eval" / scenario.name
    preset = OmegaConf.to_container(cfg.eval, resolve=True)
    meta = {"run": str(folder), "repetitions": int(cfg.repetitions), "seed": int(cfg.seed),
            "perturbations": preset, "hardware": hardware(), "jax": jax.__version__}
    summary = write_results(out, scenario, series, rows, meta, mcap=bool(cfg.mcap))
    shown = ("eval/pos_rmse_m", "eval/att_rmse_deg", "eval/final_pos_m", "eval/final_att_deg",
             "eval/crashed", "eval/time_to_target_s", "eval/oscillation_m")
    print(f"[multilift.eval] {scenario.name} x{cfg.repetitions}: " + ", ".join(
        f"{k.split('/')[1]}={summary[k]:.3f}+-{summary[k + '_std']:.3f}" for k in shown
        if k in summary), flush=True)
    return summary


if __name__ == "__main__":
    main()
