# Velocity reference (3-D) through a P loop into the acceleration chain.
# `scales`: the adapter's defaults (multilift/control/adapters.py), action_space.scales.<key>=v.
defaults:
  - /schema_action_space_vel@_here_
  - _self_

name: vel
