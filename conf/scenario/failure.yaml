# In-flight failure, no command after it (paper appendix): MAV 0, one of the two attached at
# x = +0.26 m of the hardware basket, loses power at 5 s and hangs below the load; the goal stays
# the start. The failed MAV is in no crash check and lands on a floor it alone collides with
# (team.floor_contact_mav, set by the harness); its ground contacts are counted.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: failure
duration_s: 25.0
reference: hover
start_height_m: 2.0   # the hanging MAV (about 1 m below the load) clears the floor
failed_mav: 0
failure_time_s: 5.0
team:
  layout: hardware
