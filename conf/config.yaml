# python -m multilift.run [group=option ...]; see docs/usage.md.
# `schema_run` (seed, episode_s), `schema_team`, `schema_train`, `schema_action_space_<name>` and
# the groups `reward`, `termination`, `sampling` are generated from the typed dataclasses
# (multilift/pipeline/config.py registers them), so every key exists with its one default; the
# YAML files only override (tests/test_defaults.py checks it).
defaults:
  - schema_run
  - team: n3
  - action_space: accbr
  - observation: partial
  - critic: centralized
  - train: default
  - reward: default
  - termination: default
  - sampling: default
  - _self_

history: ${default_history:${observation.name}}  # stacked observations (DEFAULT_HISTORY)
resume: null          # a run folder to continue from its last checkpoint
evaluation:
  episodes: 32        # held-out goals scored after training (noise-free)
  seed: 1000003       # never used for training
  every: 0            # also score every this many iterations (metrics.csv eval/...); 0: final only

hydra:
  help:
    app_name: multilift.run
    header: |
      python -m multilift.run [group=option ...] [key=value ...]: train MAPPO, evaluate on
      held-out goals, write a run folder (runs/<date>/<time>/). `-m +ablation=<name>` runs an
      ablation sweep, `-m +tune=<study>` an Optuna study; `controller`, `eval` and `scenario`
      are the groups of `python -m multilift.eval` (see its --help). Documentation: docs/usage.md.
    footer: |-
      Show the composed config without running: python -m multilift.run [overrides] --cfg job
  run:
    dir: runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  callbacks:
    fresh_run_folder:  # refuses hydra.run.dir=<existing run> before Hydra writes into it
      _target_: multilift.run_guard.FreshRunFolder
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.override_dirname},seed=${seed}
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [seed, resume]
