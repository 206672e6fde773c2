#!/usr/bin/env bash
# Reward-weight study (issue 6) for the 3-MAV paper task (ACCBR, partial, H = 3, centralized
# critic) on one H100/H200 under a 10-minute command cap. Rerun the SAME command until the study
# holds N_TRIALS trials: the study lives in multirun/tune/reward_weights (SQLite study.db) and
# continues from it. On a fresh machine, carry multirun/tune/reward_weights/study.db and
# study.json back first (small; the trial folders are not needed to resume).
#
# Per-trial budget: train=paper (4096 envs x 128-step rollouts, 5 epochs x 4 mini-batches,
# [1024, 512, 256, 128] ELU networks) for 52,428,800 env steps = 100 iterations (~1.5-2 min
# at ~0.6 M env steps/s incl. compilation, as the committed paper run on an H200), 32 held-out
# goals, then the objective: scenario random_goals under eval=gazebo_like, 16 repetitions of
# 20 s, score = pos RMSE [m] + att RMSE [deg] / 30 + 2 x crash rate (minimised). About 3-4 min
# a trial. Trial 0 is the paper's weights (enqueued). No new trial starts after 330 s
# (hydra.sweeper.timeout_s), so a command ends by ~9.5 min with 2-3 trials; `timeout 590`
# guards the cap (a trial cut there is marked FAILED by its missed heartbeat and still counts).
#
# Usage on the device host, from the repo root, after the wheel install line:
#   N_TRIALS=12 bash experiments/tune_gpu.sh
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
STUDY=multirun/tune/reward_weights
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader
timeout 590 python3 -m multilift.run -m +tune=reward_weights train=paper \
  train.total_env_steps=52428800 train.checkpoint_every=50 train.checkpoint_keep=1 \
  evaluation.episodes=32 hydra.sweeper.n_trials="${N_TRIALS:-12}" hydra.sweeper.timeout_s=330 \
  2>&1 | grep -E "\[HYDRA\]|Trial [0-9]+|\[multilift" | cut -c1-400
python3 -m multilift.report "$STUDY"
# Bring back the study and every trial's small files (no checkpoints, no policies).
mkdir -p "$OUT/tune"
cp -r "$STUDY/study.db" "$STUDY/study.json" "$STUDY/report" conf/experiment/tuned_reward_weights.yaml \
  "$OUT/tune/" 2>/dev/null
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/tune/hardware.txt"
for trial in "$STUDY"/trial_*; do
  mkdir -p "$OUT/tune/$(basename "$trial")"
  cp "$trial"/{config.yaml,command.txt,git_revision.txt,metrics.csv,summary.json} \
    "$OUT/tune/$(basename "$trial")/" 2>/dev/null
  [ -d "$trial/eval" ] && cp -r "$trial/eval" "$OUT/tune/$(basename "$trial")/"
done
ls "$OUT/tune"
