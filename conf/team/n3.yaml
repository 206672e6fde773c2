# 3 MAVs (TeamConfig's default num_mavs); every other key defaults from TeamConfig
# (multilift/sim/team.py)
defaults:
  - /schema_team@_here_
  - _self_

# The authors' code trains 3 MAVs on the paper's asymmetric basket (HW_ATTACHMENTS_M), as the
# real-flight scenarios fly it; TeamConfig's own default stays the regular polygon.
layout: hardware
