# MAV 0 loses power at 5 s and hangs from its cable; at 10 s the goal yaws -180 deg, drops 0.5 m
# and moves 1 m along y.
name: failure
duration_s: 25.0
reference: failure
fixed_start: true
failed_mav: 0
failure_time_s: 5.0
