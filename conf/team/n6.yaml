# 6 MAVs; every other key defaults from TeamConfig (multilift/sim/team.py)
defaults:
  - base
  - _self_

num_mavs: 6
