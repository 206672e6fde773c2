# Setpoint with the load 15.4 % heavier than trained (+0.216 kg, paper), the extra mass being
# four freely moving items: 54 g point masses on the basket floor, each sliding +-0.1 m along
# the load's x and y (joint limits, no contacts) with light damping and dry friction
# (0.05 N ~ a friction coefficient of 0.1), so the load's centre of mass shifts in flight.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: load_mismatch
duration_s: 20.0
reference: setpoint
load_mass_scale: 1.154   # total (box + items) / trained; the box itself stays 1.40 kg
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
  loose_items: 4
  loose_item_mass_kg: 0.054
  loose_item_travel_m: 0.1
  loose_item_damping_ns_m: 0.05
  loose_item_friction_n: 0.05
