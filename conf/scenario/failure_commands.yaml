# In-flight failure with commands after it (paper appendix): MAV 0 (of the two at x = +0.26 m
# of the hardware basket) loses power at 5 s; the goal yaws -180 deg at 15 s, then also moves
# 0.5 m down and 1 m along y at 25 s. The start is high enough that the MAV hanging about 1 m
# below the load stays clear of the floor after the descent.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: failure_commands
duration_s: 35.0
reference: failure_commands
reference_args:
  t_attitude: 15.0
  t_position: 25.0
start_height_m: 2.0
failed_mav: 0
failure_time_s: 5.0
team:
  layout: hardware
