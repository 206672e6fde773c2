# Pose-only figure-eight reference, at most 1 m/s and 0.5 m/s^2.
name: figure_eight
duration_s: 40.0
reference: figure_eight
fixed_start: true
team:
  layout: hardware   # the paper's 3-MAV basket (other team sizes keep theirs)
