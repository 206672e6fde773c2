defaults:
  - /schema_train@_here_
  - _self_

# The paper's MAPPO table (docs/architecture.md "Trainer settings"): TrainConfig's defaults
# (multilift/train/config.py), 1e9 env steps per ablation cell, 2e9 for the headline. Only
# what differs from them is set here.
checkpoint_every: 20
