defaults:
  - /schema_train@_here_
  - _self_

# The paper's MAPPO table (docs/architecture.md "Trainer settings"); 1e9 env steps per ablation cell, 2e9 for the headline.
num_envs: 4096
rollout_steps: 128
epochs: 5
minibatches: 4
discount: 0.99
gae_lambda: 0.95
lr_actor: 5.0e-4
lr_critic: 1.0e-4
clip_ratio: 0.1
clip_value: 0.1
entropy_coef: 0.001
value_loss_coef: 1.0
max_grad_norm: 1.0
actor_hidden: [1024, 512, 256, 128]
critic_hidden: [1024, 512, 256, 128]
activation: elu
advantage_filter: 0.5
total_env_steps: 1000000000
checkpoint_every: 20
gpu_overrides: {}
