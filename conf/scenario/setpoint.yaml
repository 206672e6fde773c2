# 2 m displacement with a (30, -20, -90) deg roll/pitch/yaw attitude command (paper, real flight).
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: setpoint
duration_s: 20.0
reference: setpoint
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
