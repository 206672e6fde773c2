defaults:
  - /schema_eval@_here_
  - _self_

# No perturbation: the training plant.
