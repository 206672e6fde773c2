# @package _global_
# Observation-set ablation: full, augmented, partial. The paper compares their training curves
# and flies partial against full with a heterogeneous team and an in-flight failure; the figure
# eight is its pose-only tracking test. `python -m multilift.run +ablation=observation`.
defaults:
  - /schema_ablation  # seeds, budget, evaluation and sweep settings (multilift/ablation/config.py)
  - override /train: paper
  - _self_

ablation:
  name: observation
  cell: ${observation.name}
  scenarios: [setpoint, heterogeneous, failure, failure_commands, figure_eight]

hydra:
  sweeper:
    params:
      observation: full,augmented,partial
