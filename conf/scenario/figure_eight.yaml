# Pose-only figure-eight reference, at most 1 m/s and 0.5 m/s^2.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: figure_eight
duration_s: 40.0
reference: figure_eight
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
