# Centralized NMPC over the taut-cable load-cable-MAV model, CasADi + IPOPT
# (multilift/baselines/nmpc.py). Every key of multilift/baselines/config.py NmpcConfig is a key
# here with its default (e.g. controller.nodes=10 controller.w_pos=20.0). `run=` is optional:
# it only supplies the task. Runs on the host: the harness steps the env one policy step at a time.
defaults:
  - /schema_nmpc@_here_
  - _self_

name: nmpc
