#!/usr/bin/env bash
# Session-9 device commands (one H100, git 67dee85 + the wheels of ../shared/gpu/wheels.sh),
# from the repo root on the device host, after the wheel install line. As run, in this order,
# on one warm machine (runs/ kept between them):
#   LIMIT_S=510 bash experiments/gpu_session9.sh first    # = gpu_session7.sh first: 6 MAVs, and
#       seed 1 of critic and observation (three processes); 6 MAVs finished, two cells cut
#   LIMIT_S=500 bash experiments/gpu_session9.sh resume   # critic, observation and history at 2
#       seeds (three processes): critic finished; the two cut cells resumed from checkpoints
#   LIMIT_S=545 bash experiments/gpu_session9.sh finish   # history and observation (two
#       processes): observation finished; history's H = 10 seed 1 trained but its evaluation
#       was cut by the limit (its policy stayed on the machine: it trains again next time)
# The second and third ran as the same ablations_gpu.sh settings typed out (the third under an
# outer `timeout -k 10 570`, not limit + 50; it ended at its own limit, so that did not act).
# Still to run, repeated until its sweeps print no "interrupted"/"new" cell:
#   bash experiments/gpu_session9.sh next     # H = 10 seed 1, action_space and team_size seed 1
# Each writes $OUT/ablations.tar (reports/<ablation>/ for the ablations it ran).
# DRY_RUN=true prints each sweep's command line and runs nothing.
set -u
here=$(dirname "$0")
source "$here/session_sweeps.sh"  # sweeps, six_mavs
case "${1:-}" in
first) bash "$here/gpu_session7.sh" first ;;
resume) sweeps MAX_JOBS=3 ABLATIONS="critic observation history" ;;
finish) sweeps MAX_JOBS=2 ABLATIONS="history observation" ;;
next) sweeps EXTRA_team_size="train.microbatches=2" MAX_JOBS=3 \
  ABLATIONS="history action_space team_size" ;;
*)
  echo "usage: bash experiments/gpu_session9.sh first|resume|finish|next" >&2
  exit 2
  ;;
esac
