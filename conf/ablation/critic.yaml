# @package _global_
# Critic ablation: centralized (global state) vs local (own observation). The paper compares
# training curves; the setpoint under gazebo_like adds a test-time number.
# `python -m multilift.run +ablation=critic`.
defaults:
  - /schema_ablation  # seeds, budget, evaluation and sweep settings (multilift/ablation/config.py)
  - override /train: paper
  - _self_

ablation:
  name: critic
  cell: ${critic.name}
  scenarios: [setpoint]

hydra:
  sweeper:
    params:
      critic: centralized,local
