defaults:
  - base
  - _self_

# No perturbation: the training plant.
