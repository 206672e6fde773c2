# 5 MAVs; every other key defaults from TeamConfig (multilift/sim/team.py)
defaults:
  - /schema_team@_here_
  - _self_

num_mavs: 5
