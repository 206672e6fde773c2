# MAV 0 is driven by a model-based position controller: its reference around the load is pulled
# out 0.7 m at 5 s and pushed in 0.3 m at 12 s (Scenario defaults out_time_s, in_time_s); the
# other MAVs run the policy; goal = hover.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: heterogeneous
duration_s: 20.0
reference: hover
model_based_mav: 0
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
