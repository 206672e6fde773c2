#!/usr/bin/env bash
# The five ablations (reports/<ablation>/): every cell trains train=paper for BUDGET env steps
# (default 201,326,592 = 384 iterations, the converged suite of task revision 2; the paper:
# 1e9) at SEEDS seeds (default 3, trained as one program), then is scored under eval=gazebo_like
# on its ablation's scenarios (conf/ablation/*.yaml). One GPU, commands of at most ~10 minutes:
#   bash experiments/ablations.sh                                 # the suite, repeated until done
#   ABLATIONS=critic bash experiments/ablations.sh                # one ablation
# A 3-MAV cell (3 x 201 M env steps) took 701 s of H200 commands (ACCBR, session 23: 1.19 M
# env steps/s for the three seeds as one program, bf16 networks, per_state critic samples,
# checkpoints included; ~100 s of first compiles, 35 s of evaluation), the suite's 18 cells
# ~3.5 GPU-hours (team sizes 4-6 cost more); on an H100 three bf16 seeds together make 1.06 M
# env steps/s, 1.15x one seed (session 22), so a cell's seeds stay in one program. Not the
# critic's float32 per_agent cells: there 3 seeds together ran at 0.90x one seed alone on an
# H100 (574 k against 640 k env steps/s, sessions 21 and 3), so they train one seed per program
# (`ablation.seeds_per_program=1`), each seed trained and evaluated before the next starts:
# ~5-6 min of an H100 per seed, so a lease that ends mid-cell keeps the seeds it finished.
# Checkpoints stay on the machine (one paper seed's networks and Adam moments are 19.3 MB: over
# the 16 MiB a returned file may hold and the ~13 MB a call can carry beside the tree and the
# wheels, session 28): send the same command again at once while it is warm (the resume loads
# its programs from the compile cache), or the interrupted cell starts over on the next
# machine; DRAIN_AT_S below keeps the last command of a lease from starting one. Three seeds
# of a cell need ~3 x 16 GiB of training temporaries: keep PARALLEL=false on an 80 GB card, and
# give the team sizes EXTRA_team_size="train.microbatches=2" (half the temporaries, the same
# update).
# The revision-1 cells (26,214,400 steps, 2 seeds) ran as
#   SEEDS=2 BUDGET=26214400 RETRY=true PARALLEL=true EXTRA_team_size="train.microbatches=2" ...
# (reports/provenance.md lists each session's command).
#
# Resumable: rerun the same command until it prints no "interrupted"/"new" cell. Finished cells
# are skipped, an interrupted one resumes where it stopped (the time limit's SIGINT lets
# training checkpoint the iteration in flight; after a hard kill, from the last periodic
# checkpoint, every 20 iterations of train=paper), failed
# ones are skipped unless RETRY=true. Sweeps live in runs/ablations/<ablation>; on a fresh
# machine they are seeded from the committed reports/<ablation>/cells/ of this code's task
# revision (multilift.ablation.seed_sweep): cells of an older one are retrained, and the
# rebuilt report lists only the new ones (replaced, not mixed). So are committed cells of
# another budget than the ablation's: where returns still rise at the suite budget, retrain
# the whole ablation at a larger one (e.g. BUDGET_critic=301989888: 576 iterations), and its
# cells replace the committed ones as they finish. (A sweep folder on a warm machine that
# already holds cells of the old budget refuses the new one by name.)
#
# A cell that another ablation committed with the same training and evaluation is copied
# from reports/, not trained (`ablation.reuse_from`, docs/ablations.md): the 3-MAV team cell is
# ACCBR's, and partial's seeds evaluated on random goals besides
# (EXTRA_observation="ablation.extra_scenarios=[random_goals]") are the history sweep's H = 3.
# Every ablation but the critic's trains the headline's fast path: the critic learns from each
# env step once (CRITIC_SAMPLES, default per_state: 1.22x the throughput of per_agent on an
# H200, the same held-out numbers within the 95 % intervals of 3 seeds;
# reports/policies/critic_per_state_105M/) and the networks run in NETWORK_DTYPE (default
# bfloat16, as the headline, the critic-samples A/B and the throughput estimates here; ~1.4x
# float32 on an H100, reports/benchmarks.md). The critic ablation trains the library defaults
# (per_agent, float32): its local-critic cell has no shared input, and its centralized cell
# was trained so (session 21) before the suite's dtype was set; its two cells share them.
#
# Settings (environment; TRITON_GEMM in experiments/xla_flags.sh): BUDGET, SEEDS, RETRY,
# ABLATIONS="action_space critic" (a subset),
# SEEDS_<ablation>=k, BUDGET_<ablation>=n and EXTRA_<ablation>="key=value ..." for one
# ablation (EXTRA_history="history=3": that cell alone, docs/ablations.md), EXTRA for all
# (e.g. EXTRA="train=tiny" on a CPU), CRITIC_SAMPLES (per_state or
# per_agent), NETWORK_DTYPE (bfloat16 or float32), VIDEO (default false: no rep0.mp4 per
# evaluation; the report keeps only each cell's .json and .csv files, so a device's videos never
# come back, and rendering them costs host time in every evaluation), LIMIT_S (default 530: the sweeps stop
# themselves, leaving the report time inside a 10-minute command), DRAIN_AT_S (unset: off; s
# seconds after the start, every sweep's program in flight trains and evaluates to its end
# and none starts after it (s below the ~20-60 s before a sweep's first program: none runs):
# runs/ablations/<ablation>/drain, multilift.ablation.drain; for
# the last command of a lease, whose unfinished seed would be lost with the machine, with the
# rest of the command left to a benchmark row). A misspelt setting is refused by name.
# PARALLEL=true runs the ablations as concurrent processes on the one GPU, at most MAX_JOBS
# (default 3; one 3-MAV cell peaks at ~10-12 GiB, 4 and 5 MAVs ask for single blocks of 13.6 and
# 17.5 GiB, and more than three processes buy no throughput: reports/provenance.md, sessions 3
# and 4). EXTRA_team_size="train.microbatches=2" halves a cell's training temporaries (the same
# update to rounding; reports/benchmarks.md, "Training memory").
# With OUT set, the report of what has finished is rebuilt into $OUT/ablations.tar every
# SNAPSHOT_S s (default 60) when a run or evaluation finished, so a killed command still returns
# every cell it finished, and at the end unless the last snapshot's report already read every
# finished cell. DRY_RUN=true prints each sweep's command line and runs nothing.
# The compile caches travel too. Each sweep keeps XLA's persistent cache in
# runs/ablations/<ablation>/jax_cache (`ablation.compilation_cache`). With OUT set, each is packed
# into $OUT/jax_cache_<ablation>.tgz with every archive, when it fits a returned file (16 MiB;
# else its size is printed and it stays on the machine). A runs/jax_cache_<ablation>.tgz carried
# to a fresh machine (carry ["runs/jax_cache_critic.tgz", ".whl"]: one at a time, as the tree,
# the wheels of experiments/device_wheels.sh and a cache share the 64 MiB a call carries) is unpacked into its sweep before the
# sweep starts, so that machine loads the programs an earlier machine of the same GPU model and
# software compiled (~60-100 s of training and ~20-25 s of evaluation compiles per cell shape)
# instead of compiling them again.
set -u
export PYTHONUNBUFFERED=1
export JAX_COMPILATION_CACHE_DIR=${JAX_COMPILATION_CACHE_DIR:-runs/jax_cache}
export JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
BUDGET=${BUDGET:-201326592}
SEEDS=${SEEDS:-3}
RETRY=${RETRY:-false}
PARALLEL=${PARALLEL:-false}
LIMIT_S=${LIMIT_S:-530}  # + up to 45 s to stop + 15-50 s of report: a 10-minute command
ABLATIONS=${ABLATIONS:-"action_space observation critic history team_size"}
OUT=${OUT:-.}
MAX_JOBS=${MAX_JOBS:-3}
SNAPSHOT_S=${SNAPSHOT_S:-60}
DRAIN_AT_S=${DRAIN_AT_S:-}
DRY_RUN=${DRY_RUN:-false}
CRITIC_SAMPLES=${CRITIC_SAMPLES:-per_state}
NETWORK_DTYPE=${NETWORK_DTYPE:-bfloat16}
VIDEO=${VIDEO:-false}
source "$(dirname "$0")/check_env.sh"
source "$(dirname "$0")/xla_flags.sh"
source "$(dirname "$0")/every.sh"
require_int BUDGET SEEDS LIMIT_S MAX_JOBS SNAPSHOT_S
[ -z "$DRAIN_AT_S" ] || require_int DRAIN_AT_S
known=$(for f in "$(dirname "$0")"/../conf/ablation/*.yaml; do basename "$f" .yaml; done)
require_among ABLATIONS "$ABLATIONS" $known
for var in $(compgen -v | grep -E '^(SEEDS|BUDGET|EXTRA)_'); do  # a misspelt one: ignored
  require_among "$var names an ablation" "${var#*_}" $known
  if [[ $var != EXTRA_* ]]; then require_int "$var"; fi
done
require_bool RETRY PARALLEL DRY_RUN VIDEO
require_among CRITIC_SAMPLES "$CRITIC_SAMPLES" per_agent per_state
require_among NETWORK_DTYPE "$NETWORK_DTYPE" bfloat16 float32
end=$((SECONDS + LIMIT_S))

budget_of() {  # budget_of <ablation>: its env steps per cell (BUDGET_<ablation>, else BUDGET)
  local key="BUDGET_$1"
  echo "${!key:-$BUDGET}"
}

sweep_command() {  # sweep_command <ablation>: sets cmd, the sweep's command line
  local seeds_key="SEEDS_$1" extra_key="EXTRA_$1" fast=(ablation.seeds_per_program=1)
  [ "$1" = critic ] || fast=("train.critic_samples=$CRITIC_SAMPLES"
    "train.network_dtype=$NETWORK_DTYPE")
  cmd=(python3 -m multilift.run +ablation="$1" ablation.seeds="${!seeds_key:-$SEEDS}"
    ablation.budget_env_steps="$(budget_of "$1")" ablation.retry_failed="$RETRY"
    ablation.video="$VIDEO"
    "${fast[@]}" hydra.sweep.dir="runs/ablations/$1" ${EXTRA:-} ${!extra_key:-})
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
  python3 -m multilift.ablation.seed_sweep "reports/$ablation/cells" "$dir" \
    --budget "$(budget_of "$ablation")" 2>&1
  if [ "$left" -le 60 ]; then echo "[ablations] time is up before $ablation"; return; fi
  if [ -n "$DRAIN_AT_S" ] && [ "$SECONDS" -ge "$DRAIN_AT_S" ]; then
    echo "[ablations] drained before $ablation"; return
  fi
  # SIGINT at the limit: training checkpoints its iteration, an evaluation finishes its
  # scenario (a first compile and rollout of a 3-seed batch: ~35 s on an H200), then SIGKILL.
  timeout --signal=INT --kill-after=45 "$left" "${cmd[@]}" 2>&1 \
    | grep -v -i -E "warn|absl|it/s\]|step/s\]" \
    | grep -E "^\[multilift|seed=|cells in|Error|stopped after|step ready in"
}

ARCHIVED=runs/ablations/.archived  # made when the report of the last archive began reading

archive() {  # the report of every sweep so far; with OUT set, also as $OUT/ablations.tar
  touch "$ARCHIVED.part"
  python3 -m multilift.report --out reports --baseline geometric=reports/baselines/geometric/gazebo_like \
    --baseline nmpc=reports/baselines/nmpc/gazebo_like runs/ablations/*/ | tail -3
  if [ "$OUT" != "." ]; then
    local present
    present=$(for a in $ABLATIONS; do [ -d "reports/$a" ] && echo "reports/$a"; done)
    # One archive: the device returns few files. The report keeps only small files per cell.
    [ -n "$present" ] && tar cf "$OUT/ablations.tar.part" $present \
      && mv "$OUT/ablations.tar.part" "$OUT/ablations.tar" && du -sh "$OUT/ablations.tar" \
      && mv "$ARCHIVED.part" "$ARCHIVED"
  fi
  pack_cache
}

pack_cache() {  # $OUT/jax_cache_<ablation>.tgz of each sweep whose cache changed, if it fits
  local ablation cache packed newer size
  [ "$OUT" != "." ] || return 0
  for ablation in $ABLATIONS; do
    cache=runs/ablations/$ablation/jax_cache packed=$OUT/jax_cache_$ablation.tgz newer=()
    [ -d "$cache" ] || continue
    [ -e "$packed" ] && newer=(-newer "$packed")
    [ -n "$(find "$cache" -type f "${newer[@]}" -print -quit)" ] || continue
    tar czf "$packed.part" -C "runs/ablations/$ablation" jax_cache || continue
    size=$(du -h "$packed.part" | cut -f1)
    if [ "$(stat -c %s "$packed.part")" -le $((16 * 1024 * 1024)) ]; then
      mv "$packed.part" "$packed" && echo "[ablations] $ablation compile cache: $size"
    else
      echo "[ablations] $ablation compile cache $size packed: too large to return"
      rm -f "$packed.part"
    fi
  done
}

finished_since_archive() {  # prints a summary.json the last archive's report may not have read
  local newer=()
  [ -e "$OUT/ablations.tar" ] && [ -e "$ARCHIVED" ] && newer=(-newer "$ARCHIVED")
  find runs/ablations -name summary.json "${newer[@]}" -print -quit
}

archive_if_finished() {  # archive if a run or evaluation finished since the last archive
  if [ -n "$(finished_since_archive)" ]; then archive > /dev/null 2>&1; fi
}

running() {  # how many of the given process ids are still alive
  local p
  for p in "$@"; do kill -0 "$p" 2>/dev/null && echo "$p"; done | wc -l
}

mkdir -p runs/ablations
rm -f runs/ablations/.done
for ablation in $ABLATIONS; do  # a carried compile cache, into its sweep
  if [ -f "runs/jax_cache_$ablation.tgz" ]; then
    mkdir -p "runs/ablations/$ablation"
    tar xzf "runs/jax_cache_$ablation.tgz" -C "runs/ablations/$ablation" \
      && echo "[ablations] $ablation compile cache unpacked:" \
        "$(find "runs/ablations/$ablation/jax_cache" -type f | wc -l) files"
  fi
done
drain_pid=""
if [ -n "$DRAIN_AT_S" ]; then  # touched again every 5 s: a sweep started since sees it too
  (sleep "$((DRAIN_AT_S > SECONDS ? DRAIN_AT_S - SECONDS : 0))"
   echo "[ablations] drain: the programs in flight finish, none starts"
   while :; do
     for ablation in $ABLATIONS; do
       mkdir -p "runs/ablations/$ablation" && touch "runs/ablations/$ablation/drain"
     done
     sleep 5
   done) & drain_pid=$!
  trap 'kill "$drain_pid" 2>/dev/null' EXIT
fi
snapshot_pid=""
if [ "$OUT" != "." ]; then
  mkdir -p "$OUT"  # an OUT that does not exist yet would lose every archive
  every "$SNAPSHOT_S" runs/ablations/.done archive_if_finished & snapshot_pid=$!
fi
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
[ -n "$drain_pid" ] && kill "$drain_pid" 2>/dev/null
[ -n "$snapshot_pid" ] && wait "$snapshot_pid"  # lets a snapshot in progress finish first
if [ "$OUT" != "." ] && [ -z "$(finished_since_archive)" ]; then
  # The last snapshot read every finished cell: a second report of the same cells would only
  # cost the command's last minute (session 34's ran past the call's 600 s).
  echo "[ablations] $OUT/ablations.tar: the last snapshot holds every finished cell"
  pack_cache
else
  archive
fi
