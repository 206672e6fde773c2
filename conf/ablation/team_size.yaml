# @package _global_
# Team-size ablation: 3 to 6 MAVs (segmented cables and load-mass randomisation above 3),
# scored on the setpoint (the paper flew 3 and 4). `python -m multilift.run +ablation=team_size`.
defaults:
  - /schema_ablation  # seeds, budget, evaluation and sweep settings (multilift/ablation/config.py)
  - override /train: paper
  - _self_

ablation:
  name: team_size
  cell: ${team.num_mavs}
  scenarios: [setpoint]

hydra:
  sweeper:
    params:
      team: n3,n4,n5,n6
