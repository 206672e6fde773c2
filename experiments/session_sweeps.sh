# Sourced by the session command files (gpu_session7.sh, gpu_session9.sh): their shared settings.
# sweeps <settings...>: ablations_gpu.sh at 2 seeds, 26,214,400 env steps a cell, failed cells
# retried, the ablations as concurrent processes, stopping itself after LIMIT_S (default 530)
# seconds; then the command's own settings (ABLATIONS, MAX_JOBS, SEEDS_/EXTRA_<ablation>).
source "$(dirname "${BASH_SOURCE[0]}")/check_env.sh"
sweeps() {
  local LIMIT_S=${LIMIT_S:-530}
  require_int LIMIT_S  # before the outer timeout's arithmetic uses it
  env SEEDS=2 BUDGET=26214400 RETRY=true PARALLEL=true LIMIT_S="$LIMIT_S" "$@" \
    timeout -k 10 $((LIMIT_S + 50)) bash "$(dirname "${BASH_SOURCE[0]}")/ablations_gpu.sh"
}
# 6 MAVs need ~2x a 3-MAV cell's memory; microbatches=2 halves its training temporaries (the
# same update to rounding) so three processes fit an H100 as well as an H200.
six_mavs=(SEEDS_team_size=1 EXTRA_team_size="train.microbatches=2")
