defaults:
  - /schema_eval@_here_
  - _self_

# Every perturbation about 2-3x gazebo_like.
pos_noise_m: 0.03
att_noise_rad: 0.03
vel_noise_m_s: 0.05
accel_noise_m_s2: 0.3
rotor_speed_noise_rad_s: 15.0
obs_latency_steps: 2
cmd_latency_substeps: 4
rotor_tau_scale: 1.25
thrust_coeff_scale: 0.9
mav_drag_coeff: 0.05
load_drag_coeff: 0.1
wind_mean_m_s: [1.5, 0.5, 0.0]
gust_std_m_s: 0.8
downwash_fraction: 0.1
