# @package _global_
# Best trial 5 of Optuna study 'reward_weights' (score=3.726), written by `python -m multilift.report`.
# Use: python -m multilift.run +experiment=tuned_reward_weights
defaults:
- override /train: paper
- _self_
train:
  total_env_steps: 13107200
  checkpoint_every: 25
  checkpoint_keep: 1
evaluation:
  episodes: 32
reward:
  pos_scale: 1.9189239478191333
  pos_sharpness: 1.9394324136167203
  ori_scale: 3.9768072241337595
  ori_sharpness: 2.2366185243695615
  down_scale: 0.18833161404017135
  down_sharpness: 1.8516618774992608
  act_scale: 0.6555669217258555
  br_scale: 0.06243883954393057
  thrust_scale: 0.5850194196844664
