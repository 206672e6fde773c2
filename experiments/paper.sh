#!/usr/bin/env bash
# The headline policy (reports/policies/paper_accbr_partial_h3): 3 MAVs, ACCBR, partial
# observations, H = 3, centralized critic, the paper's MAPPO table (train=paper) with bfloat16
# network matmuls, 157,286,400 env steps (300 iterations; ~270 s on one H100), scored on 100
# held-out goals every 50 iterations and at the end. Then copy its small files (command.txt,
# config.yaml, metrics.csv, summary.json, train_config.json, untrained_eval.json, policy/) into
# the report folder and run `make report`; experiments/eval_gazebo_like.sh scores its scenarios.
#
# Resumable: a RUN folder that holds checkpoints (every 10 iterations) continues from the last
# one, with BUDGET as its new total. Settings: RUN (runs/paper), BUDGET (157286400), LIMIT_S
# (600: the training stops itself, a rerun goes on), EXTRA="key=value ..." (a new run only; the
# advantage-filter control run paper_filter0_78M was BUDGET=78643200
# EXTRA="train.advantage_filter=0 train.checkpoint_every=25"), SEEDS (1: seeds 0 .. SEEDS-1
# train as one program, `seed=[...]`, into RUN/seed=<s>/; then, here, `python -m multilift.report
# RUN --publish reports/policies/<name>` commits the median seed with the others' numbers
# beside it, docs/usage.md "Seed sets"). DRY_RUN=true prints the command.
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
RUN=${RUN:-runs/paper} BUDGET=${BUDGET:-157286400} LIMIT_S=${LIMIT_S:-600}
DRY_RUN=${DRY_RUN:-false} SEEDS=${SEEDS:-1}
source "$(dirname "$0")/check_env.sh"
require_int BUDGET LIMIT_S SEEDS
require_bool DRY_RUN
seeds=()
if [ "$SEEDS" -gt 1 ]; then seeds=("seed=[$(seq -s, 0 $((SEEDS - 1)))]"); fi
if [ -d "$RUN/checkpoints" ] || [ -d "$RUN/seed=0/checkpoints" ]; then
  if [ -n "${EXTRA:-}" ]; then
    echo "EXTRA=${EXTRA} cannot change a resumed run ($RUN holds checkpoints)" >&2; exit 2
  fi
  cmd=(python3 -m multilift.run resume="$RUN" train.total_env_steps="$BUDGET")
else
  cmd=(python3 -m multilift.run train=paper train.network_dtype=bfloat16
    train.total_env_steps="$BUDGET" train.checkpoint_every=10 evaluation.episodes=100
    evaluation.every=50 hydra.run.dir="$RUN" "${seeds[@]}" ${EXTRA:-})
fi
if [ "$DRY_RUN" = true ]; then echo "${cmd[*]}"; exit 0; fi
timeout --signal=INT --kill-after=30 "$LIMIT_S" "${cmd[@]}" 2>&1 | grep -v -i -E "warn|absl" \
  | tr '\r' '\n' | grep -v "^ *$" | awk 'NR % 20 == 0 || /multilift|Error|error/'
for metrics in "$RUN"/metrics.csv "$RUN"/seed=*/metrics.csv; do
  if [ -f "$metrics" ]; then echo "$metrics"; tail -1 "$metrics" | cut -c1-200; fi
done
