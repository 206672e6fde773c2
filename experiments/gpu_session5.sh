#!/usr/bin/env bash
# Session-5 device commands, as run (one NVIDIA H200, git b0defab; each call under the 10-minute
# cap). They produced the session-5 cells in reports/<ablation>/cells and reports/tune/.
# From the repo root on the device host, after the wheel install line:
#   bash experiments/gpu_session5.sh sweeps   # ACC, VEL, partial, H = 3, 5 and 10 (563 s)
#   bash experiments/gpu_session5.sh shared   # team size and H = 10 beside the reward-weight
#       study, three processes on the H200 (its 139 GiB hold them; an H100's 80 GB did not hold
#       five in session 4): $OUT/ablations.tar, $OUT/tune.tar, $OUT/tune.log (600 s)
#   bash experiments/gpu_session5.sh team     # the team-size sweep alone for what was left (304 s)
set -u
here=$(dirname "$0")
case "${1:-}" in
sweeps)
  SEEDS=1 BUDGET=26214400 RETRY=true MAX_JOBS=3 LIMIT_S=530 PARALLEL=true \
    ABLATIONS="action_space observation history" timeout -k 10 580 bash "$here/ablations_gpu.sh"
  ;;
shared)
  export XLA_PYTHON_CLIENT_PREALLOCATE=false
  N_TRIALS=12 TUNE_LIMIT_S=540 TUNE_SWEEP_S=470 bash "$here/tune_gpu.sh" > "$OUT/tune.log" 2>&1 &
  SEEDS=1 BUDGET=26214400 RETRY=true MAX_JOBS=2 LIMIT_S=520 PARALLEL=true \
    ABLATIONS="team_size history" timeout -k 10 560 bash "$here/ablations_gpu.sh"
  wait
  ;;
team)
  SEEDS=1 BUDGET=26214400 RETRY=true LIMIT_S=290 ABLATIONS=team_size \
    timeout -k 10 330 bash "$here/ablations_gpu.sh"
  ;;
*)
  echo "usage: bash experiments/gpu_session5.sh sweeps|shared|team" >&2
  exit 2
  ;;
esac
