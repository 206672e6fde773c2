"""`python -m multilift.eval run=<run or policy folder> [episodes=100] [seed=S] [out=DIR]`.

Rebuilds the env from the folder's `config.yaml` and the policy from `policy/` (or the folder
itself), runs noise-free episodes on goals from the training distribution drawn with a
held-out seed, and writes `eval/random_goals/summary.json` and `episodes.csv` into the folder
(or `out`).
"""

import json
import sys
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

DEFAULT_SEED = 1000003


def _parse(argv: list[str]) -> dict:
    allowed = {"run", "episodes", "seed", "out"}
    args = {}
    for item in argv:
        key, sep, value = item.partition("=")
        if not sep or key not in allowed:
            raise SystemExit(f"[multilift.eval] bad argument {item!r}; use key=value with key in "
                             f"{sorted(allowed)}")
        args[key] = value
    if "run" not in args:
        raise SystemExit("[multilift.eval] run=<run or policy folder> is required")
    return args


def main(argv: list[str] | None = None) -> dict:
    """Evaluate a saved policy; returns the summary dict."""
    args = _parse(sys.argv[1:] if argv is None else argv)
    folder = Path(args["run"])
    policy_dir = folder / "policy" if (folder / "policy" / "network.json").exists() else folder
    config = folder / "config.yaml"
    if not (policy_dir / "network.json").exists() or not config.exists():
        raise SystemExit(f"[multilift.eval] {folder} holds no config.yaml and policy/network.json")
    from multilift.envs.env import MultiLiftEnv
    from multilift.eval.episodes import rollout_episodes
    from multilift.eval.metrics import summarize_episodes
    from multilift.run import env_config_from
    from multilift.train.checkpoint import load_policy

    env = MultiLiftEnv(env_config_from(OmegaConf.load(config)))
    policy = load_policy(policy_dir)
    episodes, seed = int(args.get("episodes", 100)), int(args.get("seed", DEFAULT_SEED))
    pos, att, survived, returns = rollout_episodes(env, policy, episodes, seed,
                                                   env.cfg.episode_steps)
    summary = {**summarize_episodes(pos, att, survived, returns), "episodes": episodes,
               "seed": seed}
    out = Path(args.get("out", folder / "eval" / "random_goals"))
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    table = np.stack([pos, np.degrees(att), survived.astype(float), returns], -1)
    np.savetxt(out / "episodes.csv", table, delimiter=",", comments="",
               header="final_pos_err_m,final_att_err_deg,survived,return", fmt="%.6g")
    print(f"[multilift.eval] {episodes} episodes: " + ", ".join(
        f"{k}={v:.3f}" for k, v in summary.items() if k.startswith("eval/")), flush=True)
    return summary


if __name__ == "__main__":
    main()
