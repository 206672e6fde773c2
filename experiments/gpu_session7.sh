#!/usr/bin/env bash
# Session-7 device commands, as run (one GPU; each call under the 10-minute cap). From the repo
# root on the device host, after the wheel install line:
#   bash experiments/gpu_session7.sh first    # 6 MAVs (1.35 N slack threshold), and the second
#       seed of critic and observation: three processes at once
#   bash experiments/gpu_session7.sh team     # 6 MAVs and critic seed 1 only (two processes),
#       for a lease too short for "first"
#   bash experiments/gpu_session7.sh second   # the second seed of history, then action_space
#   bash experiments/gpu_session7.sh six      # 6 MAVs alone (one process, the whole GPU), when
#       too little device time is left for "team" (its duration alone is not measured)
# Session 6 ran its "first" (gpu_session6.sh) but its results were lost before they were
# unpacked (the environment restarted), so this repeats it.
# Each writes $OUT/ablations.tar (reports/<ablation>/ for the ablations it ran).
# LIMIT_S (default 530) shortens a command when less device time is left. DRY_RUN=true prints
# each sweep's command line and runs nothing. Session 8 added "six"; no command ran there either
# (no machine started, two were taken back before the command returned).
set -u
source "$(dirname "$0")/session_sweeps.sh"  # sweeps, six_mavs
case "${1:-}" in
first) sweeps "${six_mavs[@]}" MAX_JOBS=3 ABLATIONS="team_size critic observation" ;;
team) sweeps "${six_mavs[@]}" MAX_JOBS=2 ABLATIONS="team_size critic" ;;
six) sweeps SEEDS_team_size=1 MAX_JOBS=1 ABLATIONS="team_size" ;;
second) sweeps MAX_JOBS=3 ABLATIONS="history observation action_space" ;;
*)
  echo "usage: bash experiments/gpu_session7.sh first|team|six|second" >&2
  exit 2
  ;;
esac
