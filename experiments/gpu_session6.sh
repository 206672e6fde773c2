#!/usr/bin/env bash
# Session-6 device commands, as run (one GPU; each call under the 10-minute cap). From the repo
# root on the device host, after the wheel install line:
#   bash experiments/gpu_session6.sh first    # 6 MAVs (restarted at the 1.35 N slack threshold)
#       and the second seed of observation, critic and history, three processes at once
#   bash experiments/gpu_session6.sh second   # what is left of history, then action_space seed 1
# Each writes $OUT/ablations.tar (reports/<ablation>/ for the ablations it ran).
set -u
here=$(dirname "$0")
case "${1:-}" in
first)
  # The 6-MAV cell of session 5 trained at the old 1.6 N threshold and never finished (no
  # checkpoint was committed): start it again from nothing rather than append to its log.
  rm -rf "reports/team_size/cells/team=n6,seed=0"
  SEEDS=2 SEEDS_team_size=1 BUDGET=26214400 RETRY=true MAX_JOBS=3 LIMIT_S=530 PARALLEL=true \
    ABLATIONS="team_size observation critic history" timeout -k 10 580 bash "$here/ablations_gpu.sh"
  ;;
second)
  SEEDS=2 BUDGET=26214400 RETRY=true MAX_JOBS=3 LIMIT_S=530 PARALLEL=true \
    ABLATIONS="history action_space" timeout -k 10 580 bash "$here/ablations_gpu.sh"
  ;;
*)
  echo "usage: bash experiments/gpu_session6.sh first|second" >&2
  exit 2
  ;;
esac
