defaults:
  - /schema_train@_here_
  - _self_

# Smallest run that exercises every part (tests, smoke checks).
num_envs: 4
rollout_steps: 8
epochs: 1
minibatches: 2
actor_hidden: [16]
critic_hidden: [16]
total_env_steps: 64
checkpoint_every: 1
