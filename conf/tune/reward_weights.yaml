# @package _global_
# python -m multilift.run -m +tune=reward_weights [train=... hydra.sweeper.n_trials=...]
# Optuna study of the reward weights lambda1..lambda9 (docs/task.md "Reward"; paper values in the
# middle of each range). Rerunning the same command continues the study in multirun/tune/<name>.
defaults:
  - override /hydra/sweeper: optuna

hydra:
  sweep:
    dir: multirun/tune/${hydra.sweeper.study_name}
    subdir: trial_${hydra.job.num}
  sweeper:
    study_name: reward_weights
    # Returns are not comparable across reward weights: prune on survival (episode length).
    pruning:
      metric: episode/length
      direction: maximize
    params:
      reward.pos_scale: {low: 0.5, high: 4.5, log: true}        # l1 (paper 1.5)
      reward.pos_sharpness: {low: 0.5, high: 4.5, log: true}    # l2, 1/m (1.5)
      reward.ori_scale: {low: 0.5, high: 4.5, log: true}        # l3 (1.5)
      reward.ori_sharpness: {low: 0.5, high: 4.5, log: true}    # l4, 1/rad (1.5)
      reward.down_scale: {low: 0.05, high: 2.0, log: true}      # l5 (0.5)
      reward.down_sharpness: {low: 0.5, high: 10.0, log: true}  # l6, 1/m (3.0)
      reward.act_scale: {low: 0.05, high: 2.0, log: true}       # l7 (0.5)
      reward.br_scale: {low: 0.05, high: 2.0, log: true}        # l8 (0.5)
      reward.thrust_scale: {low: 0.05, high: 2.0, log: true}    # l9 (0.5)
    enqueue:  # the paper's weights first: the baseline every sampled set is compared with
      - {reward.pos_scale: 1.5, reward.pos_sharpness: 1.5, reward.ori_scale: 1.5,
         reward.ori_sharpness: 1.5, reward.down_scale: 0.5, reward.down_sharpness: 3.0,
         reward.act_scale: 0.5, reward.br_scale: 0.5, reward.thrust_scale: 0.5}
