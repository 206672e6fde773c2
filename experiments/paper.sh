#!/usr/bin/env bash
# The headline policy (reports/policies/paper_accbr_partial_h3): 3 MAVs, ACCBR, partial
# observations, H = 3, centralized critic, the paper's MAPPO table (train=paper) with bfloat16
# network matmuls, 157,286,400 env steps (300 iterations; ~270 s on one H100), scored on 100
# held-out goals every 50 iterations and at the end. Then copy its small files (command.txt,
# config.yaml, metrics.csv, summary.json, train_config.json, untrained_eval.json, policy/) into
# the report folder and run `make report`; experiments/eval_gazebo_like.sh scores its scenarios.
#
# Resumable: a RUN folder that holds checkpoints continues from the last one (the time
# limit's SIGINT checkpoints the iteration it stops at; periodic ones every 20 iterations),
# with BUDGET as its new total. Settings: RUN (runs/paper), BUDGET (157286400; several
# rising totals, "104857600 201326592", train to each in turn: the run reaches the first, is
# archived, then goes on to the next in the time left; a stage starts only with more than
# 120 s left and none after one that stopped early), LIMIT_S (600, for all stages together:
# the training stops itself, a rerun goes on), EXTRA="key=value ..." (a new run only; the
# advantage-filter control run paper_filter0_78M was BUDGET=78643200
# EXTRA="train.advantage_filter=0 train.checkpoint_every=25"), SEEDS (1: seeds 0 .. SEEDS-1
# train as one program, `seed=[...]`, into RUN/seed=<s>/; then, here, `python -m multilift.report
# RUN --publish reports/policies/<name>` commits the median seed with the others' numbers
# beside it, docs/usage.md "Seed sets"). With OUT set, RUN's small files (no checkpoints, no
# tb/) are archived as $OUT/<name of RUN>_<budget>.tgz when a stage ends and as
# $OUT/<name of RUN>.tgz every SNAPSHOT_S s (default 60), so a command killed at its limit still
# returns what it had. DRY_RUN=true prints each stage's command.
set -u
export PYTHONUNBUFFERED=1
RUN=${RUN:-runs/paper} BUDGET=${BUDGET:-157286400} LIMIT_S=${LIMIT_S:-600}
DRY_RUN=${DRY_RUN:-false} SEEDS=${SEEDS:-1} OUT=${OUT:-} SNAPSHOT_S=${SNAPSHOT_S:-60}
source "$(dirname "$0")/check_env.sh"
source "$(dirname "$0")/xla_flags.sh"
source "$(dirname "$0")/every.sh"
require_int LIMIT_S SEEDS SNAPSHOT_S
require_bool DRY_RUN
previous=0
for budget in $BUDGET; do
  if ! [[ $budget =~ ^[1-9][0-9]*$ ]] || [ "$budget" -le "$previous" ]; then
    echo "BUDGET=$BUDGET must be a positive integer, or several rising ones" >&2; exit 2
  fi
  previous=$budget
done
if [ "$previous" -eq 0 ]; then echo "BUDGET is empty: give env-step totals" >&2; exit 2; fi
seeds=()
if [ "$SEEDS" -gt 1 ]; then seeds=("seed=[$(seq -s, 0 $((SEEDS - 1)))]"); fi
resumed=false
if [ -d "$RUN/checkpoints" ] || [ -d "$RUN/seed=0/checkpoints" ]; then
  resumed=true
  if [ -n "${EXTRA:-}" ]; then
    echo "EXTRA=${EXTRA} cannot change a resumed run ($RUN holds checkpoints)" >&2; exit 2
  fi
fi

stage_command() {  # stage_command <budget>: sets cmd, the command line that trains RUN to it
  if [ "$resumed" = true ]; then
    cmd=(python3 -m multilift.run resume="$RUN" train.total_env_steps="$1")
  else
    cmd=(python3 -m multilift.run train=paper train.network_dtype=bfloat16
      train.total_env_steps="$1" evaluation.episodes=100
      evaluation.every=50 hydra.run.dir="$RUN" "${seeds[@]}" ${EXTRA:-})
  fi
}

if [ "$DRY_RUN" = true ]; then  # one command line per stage; nothing runs
  for budget in $BUDGET; do stage_command "$budget"; echo "${cmd[*]}"; resumed=true; done
  exit 0
fi

archive() {  # archive <file>: RUN's small files as $OUT/<file> (unpack with -C runs/)
  tar czf "$OUT/$1.part" --exclude=checkpoints --exclude=tb -C "$(dirname "$RUN")" \
    "$(basename "$RUN")" 2>/dev/null && mv "$OUT/$1.part" "$OUT/$1"
}

end=$((SECONDS + LIMIT_S))
stop=$(mktemp -u)  # exists once the stages are over: the snapshots then stop
snapshot_pid=""
if [ -n "$OUT" ]; then
  mkdir -p "$OUT"
  every "$SNAPSHOT_S" "$stop" archive "$(basename "$RUN").tgz" & snapshot_pid=$!
fi
for budget in $BUDGET; do
  left=$((end - SECONDS))
  if [ "$left" -le 120 ]; then echo "[paper] no time left for the stage to $budget"; break; fi
  stage_command "$budget"
  echo "[paper] stage to $budget env steps, at most $left s"
  timeout --signal=INT --kill-after=30 "$left" "${cmd[@]}" 2>&1 | grep -v -i -E "warn|absl" \
    | tr '\r' '\n' | grep -v "^ *$" | awk 'NR % 20 == 0 || /multilift|Error|error/'
  status=${PIPESTATUS[0]}
  resumed=true
  if [ -n "$OUT" ]; then archive "$(basename "$RUN")_$budget.tgz"; fi
  if [ "$status" -ne 0 ]; then echo "[paper] the stage to $budget stopped (exit $status)"; break; fi
done
touch "$stop"
[ -n "$snapshot_pid" ] && wait "$snapshot_pid"  # lets a snapshot in progress finish first
rm -f "$stop"
if [ -n "$OUT" ]; then archive "$(basename "$RUN").tgz"; fi
for metrics in "$RUN"/metrics.csv "$RUN"/seed=*/metrics.csv; do
  if [ -f "$metrics" ]; then echo "$metrics"; tail -1 "$metrics" | cut -c1-200; fi
done
