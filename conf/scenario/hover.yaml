defaults:
  - /schema_scenario@_here_  # Scenario's defaults (multilift/eval/harness.py)
  - _self_

name: hover
duration_s: 10.0
reference: hover
