# Acceleration only (3-D); body rates from the tilt loop.
# `scales`: the adapter's defaults (multilift/control/adapters.py), action_space.scales.<key>=v.
defaults:
  - /schema_action_space_acc@_here_
  - _self_

name: acc
