# 2 m displacement with a (30, -20, -90) deg roll/pitch/yaw attitude command (paper, real flight).
name: setpoint
duration_s: 20.0
reference: setpoint
fixed_start: true
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
