defaults:
  - /schema_eval@_here_
  - _self_

# Moderate, all switched on: our stand-in for the paper's Gazebo + RotorS stage.
pos_noise_m: 0.01          # motion-capture / VIO grade position noise
att_noise_rad: 0.01        # ~0.6 deg attitude noise
vel_noise_m_s: 0.02
accel_noise_m_s2: 0.1      # MEMS IMU after its own anti-alias filter
rotor_speed_noise_rad_s: 5.0   # ESC rpm telemetry, ~0.5 % of hover speed
obs_latency_steps: 1       # 10 ms state-estimate delay
cmd_latency_substeps: 2    # 6.7 ms command transport
rotor_tau_scale: 1.1       # motors 10 % slower than modelled
thrust_coeff_scale: 0.95   # 5 % weaker propellers
mav_drag_coeff: 0.02       # N s^2/m^2, quadrotor frame
load_drag_coeff: 0.05      # box of 0.6 x 0.5 m
wind_mean_m_s: [0.5, 0.0, 0.0]
gust_std_m_s: 0.3
gust_time_constant_s: 2.0
downwash_fraction: 0.05
