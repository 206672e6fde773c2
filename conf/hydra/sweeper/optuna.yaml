# multilift's Optuna sweeper (multilift/tune/sweeper.py); a study in conf/tune/ selects it and
# sets study_name and params. Every key can be overridden: hydra.sweeper.n_trials=50 ...
defaults:
  - /schema_objective@objective  # Objective's defaults (multilift/tune/objective.py)
  - _self_

_target_: hydra_plugins.multilift_optuna_sweeper.OptunaSweeper
_recursive_: false    # the sweeper instantiates sampler and pruner itself (seeding per trial)
study_name: ???
# null: sqlite:///<study folder>/study.db; any SQLAlchemy URL (workers share it), by default from
# $MULTILIFT_STUDY_STORAGE so a password need not be typed (it is recorded masked either way)
storage: ${oc.env:MULTILIFT_STUDY_STORAGE,null}
n_trials: 20          # total over all sessions and workers: rerunning continues the study up to it
timeout_s: null       # start no new trial after this many seconds (the running one finishes)
heartbeat_s: 60       # a trial whose process died is marked FAILED after 2 missed heartbeats
sampler:
  _target_: optuna.samplers.TPESampler
  seed: 0             # trial k draws with seed + k: concurrent workers and a resume draw anew
  multivariate: true
pruner: null          # e.g. {_target_: optuna.pruners.MedianPruner, n_startup_trials: 5, n_warmup_steps: 20}
pruning:              # the intermediate value a pruner sees: a metrics.csv column each iteration
  metric: episode/return
  direction: maximize
objective:            # multilift/tune/objective.py; eval (gazebo_like), seed, no_survivors there
  scenario: random_goals  # conf/scenario/ under `eval`; null: the run's held-out goals (summary.json)
  repetitions: 16
  metrics:
    eval/pos_rmse_m: minimize
    eval/att_rmse_deg: minimize
    eval/crashed: minimize
  weights:            # null: multi-objective (one per metric); else one weighted score, minimised
    eval/pos_rmse_m: 1.0
    eval/att_rmse_deg: 0.0333   # 30 deg weighs like 1 m
    eval/crashed: 2.0           # crash rate
compilation_cache: ${hydra.sweep.dir}/jax_cache  # persistent XLA cache (null: off): programs compile once per study
params: {}            # key -> {low, high[, log, step, type: int]} or {choices: [...]}
enqueue: []           # points ({key: value}) a new study tries first, e.g. the paper's values
