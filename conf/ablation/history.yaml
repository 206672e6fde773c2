# @package _global_
# History-length ablation: H in {1, 2, 3, 5, 10} stacked observations. The paper compares
# training curves and the test-time reward (here: the return on random goals under gazebo_like).
# `python -m multilift.run +ablation=history`.
defaults:
  - /schema_ablation  # seeds, budget, evaluation and sweep settings (multilift/ablation/config.py)
  - override /train: paper
  - _self_

ablation:
  name: history
  cell: ${history}
  scenarios: [random_goals]

hydra:
  sweeper:
    params:
      history: 1,2,3,5,10
