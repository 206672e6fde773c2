#!/usr/bin/env bash
# Session-2 device commands (one H100; each call stays under the 10-minute command cap).
# From the repo root on the device host, after the wheel install line:
#   bash experiments/gpu_session2.sh bench [secs]              # benchmark rows (issues 2 and 3)
#   bash experiments/gpu_session2.sh train <env_steps> <secs>  # start or continue the paper run
# `train` starts reports/policies/paper_accbr_partial_h3's successor (bf16 networks, evaluation
# every 50 iterations on 100 held-out goals) in /tmp/paper_bf16, or resumes it with a new
# budget; it stops after <secs> (the run resumes from its last checkpoint on the next call) and
# copies the small files, plus the newest checkpoint in 15 MiB parts, into $OUT.
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
RUN=/tmp/paper_bf16
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/hardware.txt"
python3 -c "import jax; print('jax', jax.__version__, jax.devices())" >> "$OUT/hardware.txt"
case "$1" in
bench)
  timeout "${2:-450}" python3 -m multilift.bench --teams 3 4 --batches 4096 16384 --steps 50 \
    --train-envs 4096 16384 --out /tmp/bench 2>&1 | grep -v -i -E "warn|absl"
  cp /tmp/bench/bench_*.json "$OUT/"
  ;;
train)
  if [ -d "$RUN/checkpoints" ]; then
    args=(resume="$RUN" train.total_env_steps="$2")
  else
    args=(train=paper train.network_dtype=bfloat16 train.total_env_steps="$2"
          train.checkpoint_every=10 evaluation.episodes=100 evaluation.every=50
          hydra.run.dir="$RUN")
  fi
  timeout "$3" python3 -m multilift.run "${args[@]}" 2>&1 | grep -v -i -E "warn|absl" \
    | tr '\r' '\n' | grep -v "^ *$" | awk 'NR % 20 == 0 || /multilift|Error|error/'
  (cd "$RUN" && tar cf "$OUT/run_small.tar" --exclude=checkpoints --exclude=tb --exclude=.hydra .)
  last=$(ls "$RUN/checkpoints" | grep -E '^[0-9]+$' | sort -n | tail -1)
  (cd "$RUN/checkpoints" && tar cf - "$last") | split -b 15m - "$OUT/ckpt_$last.tar.part-"
  tail -2 "$RUN/metrics.csv" | cut -c1-200
  ;;
esac
ls -la "$OUT"
