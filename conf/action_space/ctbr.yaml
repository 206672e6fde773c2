# Collective thrust + body rates (4-D) straight into INDI; no disturbance compensation.
# `scales`: the adapter's defaults (multilift/control/adapters.py), action_space.scales.<key>=v.
defaults:
  - /schema_action_space_ctbr@_here_
  - _self_

name: ctbr
