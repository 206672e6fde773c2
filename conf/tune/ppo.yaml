# @package _global_
# python -m multilift.run -m +tune=ppo [train=... hydra.sweeper.n_trials=...]
# Optuna study of the MAPPO learning rates, ratio clip and entropy bonus (paper values inside
# each range). Rerunning the same command continues the study in multirun/tune/<name>.
defaults:
  - override /hydra/sweeper: optuna

hydra:
  sweep:
    dir: multirun/tune/${hydra.sweeper.study_name}
    subdir: trial_${hydra.job.num}
  sweeper:
    study_name: ppo
    params:
      train.lr_actor: {low: 1.0e-5, high: 2.0e-3, log: true}     # paper 5e-4 (code 5e-5)
      train.lr_critic: {low: 1.0e-5, high: 2.0e-3, log: true}    # 1e-4
      train.clip_ratio: {low: 0.05, high: 0.3}                   # 0.1
      train.entropy_coef: {low: 1.0e-5, high: 1.0e-2, log: true} # 1e-3
    enqueue:  # the paper's values first
      - {train.lr_actor: 5.0e-4, train.lr_critic: 1.0e-4, train.clip_ratio: 0.1,
         train.entropy_coef: 1.0e-3}
