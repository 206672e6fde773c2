seed: 0
episode_s: 20.0
team:
  num_mavs: 4
  cable_length_m: 1.0
  cable_mass_kg: 0.0236
  cable_segments: null
  cable_tilt_deg: 35.0
  attachments_m: null
  attachment_radius_m: null
  load_mass_kg: 1.4
  load_inertia_kg_m2:
  - 0.02625
  - 0.03792
  - 0.05892
  load_half_size_m:
  - 0.3
  - 0.25
  - 0.06
  load_com_offset_m:
  - 0.0
  - 0.0
  - 0.0
  mav_mass_kg: 0.6
  mav_inertia_kg_m2:
  - 0.00164
  - 0.00184
  - 0.003
  joint_armature_kg_m2: 0.0001
  joint_damping_nms: 0.001
  layout: default
  contacts: false
  floor_contact_mav: -1
  loose_items: 0
  loose_item_mass_kg: 0.054
  loose_item_travel_m: 0.1
  loose_item_damping_ns_m: 0.05
  loose_item_friction_n: 0.05
  timestep_s: 0.0033333333333333335
action_space:
  scales:
    acc_scale_m_s2: 5.0
    rate_scale_rad_s: 3.0
  name: accbr
observation:
  name: partial
critic:
  name: centralized
train:
  num_envs: 4096
  rollout_steps: 128
  epochs: 5
  minibatches: 4
  microbatches: 2
  num_devices: null
  discount: 0.99
  gae_lambda: 0.95
  normalize_advantages: true
  advantage_filter: 0.5
  lr_actor: 0.0005
  lr_critic: 0.0001
  max_grad_norm: 1.0
  clip_ratio: 0.1
  clip_value: 0.1
  entropy_coef: 0.001
  value_loss_coef: 1.0
  critic_samples: per_state
  actor_hidden:
  - 1024
  - 512
  - 256
  - 128
  critic_hidden:
  - 1024
  - 512
  - 256
  - 128
  activation: elu
  init_log_std: 0.0
  min_log_std: -20.0
  max_log_std: 2.0
  network_dtype: bfloat16
  normalize_observations: true
  normalize_values: true
  obs_clip: 5.0
  total_env_steps: 201326592
  seed: 0
  checkpoint_every: 20
  checkpoint_keep: 3
  log_every: 1
  deterministic: false
  wandb: 'off'
  wandb_project: multilift
  gpu_overrides: {}
reward:
  pos_scale: 1.5
  pos_sharpness: 1.5
  ori_scale: 1.5
  ori_sharpness: 1.5
  down_scale: 0.5
  down_sharpness: 3.0
  act_scale: 0.5
  br_scale: 0.5
  thrust_scale: 0.5
termination:
  min_height_m: 0.1
  max_load_cable_angle_deg: 135.0
  max_cable_mav_angle_deg: 90.0
  min_cable_distance_m: 0.2
  min_mav_distance_m: null
  bounds_m: 5.0
  slack_tension_n: null
sampling:
  spawn_xy_m: 1.0
  spawn_z_m:
  - 0.5
  - 1.5
  goal_xy_m: 1.0
  goal_z_m:
  - 0.5
  - 1.5
  goal_tilt_deg: 45.0
  goal_yaw_deg: 180.0
  spawn_yaw_deg: 180.0
  load_mass_kg: null
  spawn_perturbation_deg: 0.0
history: 3
evaluation:
  episodes: 32
  seed: 1000003
  every: 0
ablation:
  name: team_size
  cell: 4
  seeds: 3
  seeds_per_program: 1
  budget_env_steps: 201326592
  scenarios:
  - setpoint
  extra_scenarios: []
  eval: gazebo_like
  repetitions: 10
  eval_seed: 0
  scenario_duration_s: null
  retry_failed: false
  video: false
  compilation_cache: true
  reuse_from: reports
