# @package _global_
# Action-space ablation: ACCBR, CTBR, ACC, VEL, each trained with the same budget
# (ablation.budget_env_steps) and seeds, then scored on the setpoint under gazebo_like
# (the paper: Gazebo, 10 runs per policy). `python -m multilift.run +ablation=action_space`.
defaults:
  - /schema_ablation  # seeds, budget, evaluation and sweep settings (multilift/ablation/config.py)
  - override /train: paper
  - _self_

ablation:
  name: action_space
  cell: ${action_space.name}
  scenarios: [setpoint]

hydra:
  sweeper:
    params:
      action_space: accbr,ctbr,acc,vel
