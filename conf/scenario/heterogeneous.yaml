# MAV 0 is driven by a model-based position controller: its reference around the load is pulled
# out 0.7 m at 5 s and pushed in 0.3 m at 12 s; the other MAVs run the policy; goal = hover.
name: heterogeneous
duration_s: 20.0
reference: hover
fixed_start: true
model_based_mav: 0
out_time_s: 5.0
in_time_s: 12.0
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
