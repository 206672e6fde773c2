#!/usr/bin/env bash
# One device command (H100/H200, 10 min cap): GPU physics tests, env throughput, and the paper
# configuration trained for as long as the lease allows (checkpoints every 10 iterations).
# Usage on the device host, from the repo root, after the wheel install line: bash experiments/gpu_session1.sh
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
mkdir -p "$OUT"
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv | tee "$OUT/hardware.txt"
python3 -c "import jax; print('jax', jax.__version__, jax.devices())" | tee -a "$OUT/hardware.txt"
python3 -m pytest -q -p no:cacheprovider -o addopts="" tests/sim/test_gpu_physics.py 2>&1 | tail -3 | tee "$OUT/gpu_tests.txt"
timeout 150 python3 -m multilift.bench --teams 3 --batches 4096 16384 --steps 50 --out "$OUT/bench" 2>&1 | grep -v -i warn
timeout 60 python3 -m multilift.bench --teams 6 --batches 16384 --steps 50 --out "$OUT/bench6" 2>&1 | grep -v -i warn
timeout "${TRAIN_S:-330}" python3 -m multilift.run train=paper train.total_env_steps=300000000 \
  train.checkpoint_every=10 evaluation.episodes=100 hydra.run.dir="$OUT/paper_accbr_partial_h3" 2>&1 \
  | grep -v -i -E "warn|absl" | tail -15
ls "$OUT/paper_accbr_partial_h3"
