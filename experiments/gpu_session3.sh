#!/usr/bin/env bash
# Session-3 device commands (one H100; each call stays under the 10-minute command cap).
# From the repo root on the device host, after the wheel install line:
#   bash experiments/gpu_session3.sh bench     # env rows N = 4, 6 (issue 2); training rows (issue 3)
#   bash experiments/gpu_session3.sh filter0 <secs>
#       the paper run of reports/policies/paper_accbr_partial_h3 (bf16, seed 0) with
#       train.advantage_filter=0 for 78.6 M env steps (its time to target), evaluated on 100
#       held-out goals every 50 iterations: the advantage filter's effect on the learning curve
#   bash experiments/gpu_session3.sh parallel  # the ablation sweeps (experiments/ablations_gpu.sh,
#       PARALLEL=true) with, beside them on the one GPU, filter0 (FILTER0=true, as run in session 3)
#       and the reward-weight study (TUNE=true, experiments/tune_gpu.sh -> $OUT/tune.tar)
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
export JAX_COMPILATION_CACHE_DIR=/tmp/jax_cache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/hardware.txt"
python3 -c "import jax; print('jax', jax.__version__, jax.devices())" >> "$OUT/hardware.txt"
quiet() { grep -v -i -E "warn|absl" | tr '\r' '\n' | grep -v "^ *$"; }

filter0() {  # filter0 <secs>
  local run=/tmp/filter0 args
  if [ -d "$run/checkpoints" ]; then
    args=(resume="$run")
  else
    args=(train=paper train.network_dtype=bfloat16 train.advantage_filter=0
          train.total_env_steps=78643200 train.checkpoint_every=25 evaluation.episodes=100
          evaluation.every=50 hydra.run.dir="$run")
  fi
  timeout --signal=INT --kill-after=20 "$1" python3 -m multilift.run "${args[@]}" 2>&1 | quiet \
    | awk 'NR % 20 == 0 || /multilift|Error|error/'
  (cd "$run" && tar cf "$OUT/filter0_small.tar" --exclude=checkpoints --exclude=tb .)
  tail -1 "$run/metrics.csv" | cut -c1-160
}

case "$1" in
bench)
  timeout 300 python3 -m multilift.bench --teams 4 6 --batches 4096 16384 --steps 50 \
    --train-envs --out /tmp/bench_env 2>&1 | quiet
  timeout 240 python3 -m multilift.bench --teams --train-envs 4096 16384 \
    --train-dtypes float32 bfloat16 --out /tmp/bench_train 2>&1 | quiet
  timeout 60 python3 -m multilift.bench --teams --train-envs 4096 --train-dtypes bfloat16 \
    --train-filters 0.0 --out /tmp/bench_filter0 2>&1 | quiet
  for d in env train filter0; do
    for f in /tmp/bench_$d/bench_*.json; do cp "$f" "$OUT/${d}_$(basename "$f")"; done
  done
  ;;
filter0)
  filter0 "${2:-540}"
  ;;
parallel)
  export XLA_PYTHON_CLIENT_PREALLOCATE=false
  if [ "${FILTER0:-false}" = true ]; then filter0 "${LIMIT_S:-540}" > "$OUT/filter0.log" 2>&1 & fi
  if [ "${TUNE:-false}" = true ]; then bash experiments/tune_gpu.sh > "$OUT/tune.log" 2>&1 & fi
  PARALLEL=true bash experiments/ablations_gpu.sh
  wait
  tail -5 "$OUT"/*.log 2>/dev/null
  ;;
esac
ls -la "$OUT"
