# Centralized geometric cascade (multilift/baselines/geometric.py). Every gain of
# multilift/baselines/config.py GeometricGains is a key here with its default
# (e.g. controller.pos_kp_1_s2=3.0). `run=` is optional: it only supplies the task.
defaults:
  - /schema_geometric@_here_
  - _self_

name: geometric
