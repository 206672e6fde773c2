#!/usr/bin/env bash
# The five ablations on one GPU (H100 / H200) in commands of at most ~10 minutes. Every cell
# trains the paper's MAPPO table (train=paper: 4096 envs x 128 rollout steps, [1024, 512, 256,
# 128] ELU) for BUDGET env steps with SEEDS seeds, then is scored under eval=gazebo_like on the
# paper's scenarios for that ablation, 10 repetitions each (conf/ablation/*.yaml).
#
# Budget per cell (stated): BUDGET=26214400 env steps = 50 iterations (the paper: 1e9), SEEDS=2.
# Time per cell on an H200 (3 MAVs, from reports/benchmarks.md: ~0.6 M env steps/s while
# training, ~40 s of compilation): ~45 s training + ~1-2 min compiling and evaluating; 6 MAVs
# train ~3x slower. 18 cells x 2 seeds = 36 cell runs: ~1.5 h of device time, ~10 commands.
# SEEDS=1 halves it; SEEDS_<ablation>=k overrides it for one ablation (SEEDS=2 SEEDS_team_size=1);
# ABLATIONS="action_space critic" runs a subset; EXTRA="key=value ..." adds
# overrides to every sweep (e.g. EXTRA="train=tiny ..." for a dry run on a CPU), and
# EXTRA_<ablation>="key=value ..." to one of them (EXTRA_team_size="train.microbatches=2").
#
# Resumable: rerun the same command until it prints no "interrupted"/"new" cell. Finished cells
# are skipped, the interrupted one resumes from its last checkpoint (every 5 iterations), failed
# ones are skipped (RETRY=true retries them). Sweep folders live in runs/ablations/<ablation>
# (kept while the device machine stays warm); on a fresh machine they are seeded from the
# committed reports/<ablation>/cells/, so only unfinished cells start again.
#
# PARALLEL=true runs the ablations as concurrent processes on the one GPU (no preallocation,
# one log per ablation in runs/ablations/<ablation>.log): their compilations and evaluations
# (host CPU) overlap the others' training (GPU), which is most of a small-budget cell's time.
# At most MAX_JOBS (default 3) run at once: in session 3, six processes at 4,096 envs ran out of
# the H100's 80 GB (one cell needs ~10-12 GiB at its peak), and each trained at 110-170 k env
# steps/s (three: ~290 k/s each), so more processes buy no throughput. In session 4, four sweeps
# beside the reward-weight study (five processes) ran out of memory again: 4 and 5 MAVs ask for
# single blocks of 13.6 and 17.5 GiB. MAX_JOBS counts only these sweeps, so leave room for
# anything else on the GPU, and give team_size at most one neighbour.
# EXTRA="train.microbatches=2" halves a cell's training temporaries (the same update to
# rounding; reports/benchmarks.md, "Training memory"); it names no cell, so finished cells are
# still skipped. Its GPU speed cost is not measured yet.
#
# A command can be killed at its limit (the call's timeout, or the session's device time running
# out): while the sweeps run, the report of what has finished so far is rebuilt into
# $OUT/ablations.tar every SNAPSHOT_S seconds (default 60) when a run or an evaluation finished
# since the last one (written whole, then renamed), so a killed command still returns every cell
# it finished. A machine taken back for other work returns nothing (twice in session 8): keep
# each command short enough that losing one costs little.
#
# Usage on the device host, from the repo root (after the wheel install line):
#   bash experiments/ablations_gpu.sh   # results: $OUT/ablations.tar of reports/<ablation>/ (commit)
# DRY_RUN=true prints each sweep's command line and runs nothing (check a command file on a CPU).
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
export JAX_COMPILATION_CACHE_DIR=${JAX_COMPILATION_CACHE_DIR:-runs/jax_cache}
export JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
BUDGET=${BUDGET:-26214400}
SEEDS=${SEEDS:-2}
RETRY=${RETRY:-false}
PARALLEL=${PARALLEL:-false}
LIMIT_S=${LIMIT_S:-540}          # leaves the rest of a 10-minute command for the report
ABLATIONS=${ABLATIONS:-"action_space observation critic history team_size"}
OUT=${OUT:-.}
MAX_JOBS=${MAX_JOBS:-3}
SNAPSHOT_S=${SNAPSHOT_S:-60}
DRY_RUN=${DRY_RUN:-false}
source "$(dirname "$0")/check_env.sh"
require_int BUDGET SEEDS LIMIT_S MAX_JOBS SNAPSHOT_S
known=$(for f in "$(dirname "$0")"/../conf/ablation/*.yaml; do basename "$f" .yaml; done)
require_among ABLATIONS "$ABLATIONS" $known
for var in $(compgen -v | grep -E '^(SEEDS|EXTRA)_'); do  # a misspelt one would be ignored
  require_among "$var names an ablation" "${var#*_}" $known
  if [[ $var == SEEDS_* ]]; then require_int "$var"; fi
done
require_bool RETRY PARALLEL DRY_RUN
end=$((SECONDS + LIMIT_S))

sweep_command() {  # sweep_command <ablation>: sets cmd, the sweep's command line
  local seeds_key="SEEDS_$1" extra_key="EXTRA_$1"
  cmd=(python3 -m multilift.run +ablation="$1" ablation.seeds="${!seeds_key:-$SEEDS}"
    ablation.budget_env_steps="$BUDGET" ablation.retry_failed="$RETRY" train.checkpoint_every=5
    hydra.sweep.dir="runs/ablations/$1" ${EXTRA:-} ${!extra_key:-})
}

if [ "$DRY_RUN" = true ]; then  # the sweeps' command lines, one per ablation; nothing runs
  for ablation in $ABLATIONS; do sweep_command "$ablation"; echo "${cmd[*]}"; done
  exit 0
fi
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader

sweep() {  # sweep <ablation>: run (or resume) one ablation until done or the time is up
  local ablation=$1 dir=runs/ablations/$1 left=$((end - SECONDS)) cmd
  sweep_command "$ablation"
  mkdir -p "$dir"
  if [ -d "reports/$ablation/cells" ]; then cp -rn "reports/$ablation/cells/." "$dir/"; fi
  if [ "$left" -le 60 ]; then echo "[ablations_gpu] time is up before $ablation"; return; fi
  timeout --signal=INT --kill-after=30 "$left" "${cmd[@]}" 2>&1 \
    | grep -v -i -E "warn|absl|it/s\]|step/s\]" | grep -E "^\[multilift|seed=|cells in|Error"
}

archive() {  # the report of every sweep so far; with OUT set, also as $OUT/ablations.tar
  python3 -m multilift.report --out reports --baseline geometric=reports/baselines/geometric/gazebo_like \
    --baseline nmpc=reports/baselines/nmpc/gazebo_like runs/ablations/*/ | tail -3
  if [ "$OUT" != "." ]; then
    local present
    present=$(for a in $ABLATIONS; do [ -d "reports/$a" ] && echo "reports/$a"; done)
    # One archive: the device returns few files. The report keeps only small files per cell.
    [ -n "$present" ] && tar cf "$OUT/ablations.tar.part" $present \
      && mv "$OUT/ablations.tar.part" "$OUT/ablations.tar" && du -sh "$OUT/ablations.tar"
  fi
}

finished_since_archive() {  # prints a summary.json written after $OUT/ablations.tar, if any
  local newer=()
  [ -e "$OUT/ablations.tar" ] && newer=(-newer "$OUT/ablations.tar")
  find runs/ablations -name summary.json "${newer[@]}" -print -quit
}

snapshots() {  # every SNAPSHOT_S s, archive if a run or evaluation finished; stop at .done
  local next=$((SECONDS + SNAPSHOT_S))
  while [ ! -e runs/ablations/.done ]; do
    sleep 2
    if [ "$SECONDS" -ge "$next" ]; then
      [ -n "$(finished_since_archive)" ] && archive > /dev/null 2>&1
      next=$((SECONDS + SNAPSHOT_S))
    fi
  done
}

running() {  # how many of the given process ids are still alive
  local p
  for p in "$@"; do kill -0 "$p" 2>/dev/null && echo "$p"; done | wc -l
}

mkdir -p runs/ablations
rm -f runs/ablations/.done
snapshot_pid=""
if [ "$OUT" != "." ]; then snapshots & snapshot_pid=$!; fi
if [ "$PARALLEL" = true ]; then
  export XLA_PYTHON_CLIENT_PREALLOCATE=false
  sweeps=()
  for ablation in $ABLATIONS; do
    while [ "$(running "${sweeps[@]}")" -ge "$MAX_JOBS" ]; do sleep 5; done
    sweep "$ablation" > "runs/ablations/$ablation.log" 2>&1 &
    sweeps+=($!)
  done
  wait "${sweeps[@]}"
  for ablation in $ABLATIONS; do echo "== $ablation"; tail -25 "runs/ablations/$ablation.log"; done
else
  for ablation in $ABLATIONS; do sweep "$ablation"; done
fi
touch runs/ablations/.done
[ -n "$snapshot_pid" ] && wait "$snapshot_pid"  # lets a snapshot in progress finish first
archive
