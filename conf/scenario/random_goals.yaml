# Goals from the training distribution; spawn random too.
defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: random_goals
duration_s: 20.0
fixed_start: false
