defaults:
  - /schema_train@_here_
  - _self_

# Embedded default: about 10 minutes on a 2-core CPU, learns visibly. On a GPU it scales up
# (gpu_overrides) and says so.
num_envs: 64
rollout_steps: 32
epochs: 4
minibatches: 4
lr_actor: 5.0e-4
lr_critic: 5.0e-4
actor_hidden: [128, 128]
critic_hidden: [128, 128]
entropy_coef: 0.001
total_env_steps: 2000000
checkpoint_every: 25
log_every: 1
gpu_overrides:
  num_envs: 4096
  rollout_steps: 64
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  total_env_steps: 50000000
