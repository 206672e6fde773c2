# Acceleration + roll/pitch body-rate feed-forward (5-D), disturbance-compensating chain.
# `scales`: the adapter's defaults (multilift/control/adapters.py), action_space.scales.<key>=v.
defaults:
  - /schema_action_space_accbr@_here_
  - _self_

name: accbr
