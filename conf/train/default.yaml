defaults:
  - /schema_train@_here_
  - _self_

# Embedded default: about 10 minutes on a 2-core CPU (4.19 M env steps at ~8,400/s: 650 s in
# all). One seed is an anecdote: held-out survival 97 % in sessions 14-18 and 78 % in session 19
# after a change at rounding level (88 % and 94 % for seeds 0 and 1 as one program), median final
# error 0.15 m / 34-50 deg; 2 M steps at 64 envs gave 66 %, 0.43 m / 76 deg. On a GPU it scales
# up (gpu_overrides) and says so. Keys not set here keep TrainConfig's defaults
# (multilift/train/config.py).
num_envs: 128
rollout_steps: 32
epochs: 4
lr_critic: 5.0e-4
actor_hidden: [128, 128]
critic_hidden: [128, 128]
total_env_steps: 4194304  # 1024 iterations of 128 envs x 32 steps
checkpoint_every: 25
gpu_overrides:
  num_envs: 4096
  rollout_steps: 64
  actor_hidden: [512, 256, 128]
  critic_hidden: [512, 256, 128]
  total_env_steps: 50000000
