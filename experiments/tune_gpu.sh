#!/usr/bin/env bash
# Reward-weight study (issue 6) for the 3-MAV paper task (ACCBR, partial, H = 3, centralized
# critic): one command of ~9 minutes on one H100/H200 (session 5: 6 trials on a shared H200).
#
# Per-trial budget: train=paper (4096 envs x 128-step rollouts, 5 epochs x 4 mini-batches,
# [1024, 512, 256, 128] ELU networks) for 13,107,200 env steps = 25 iterations (~26 s at the
# ~0.5 M env steps/s of a GPU shared with other processes; the paper run reached 2000-step
# episodes after ~26 iterations, so the trials rank how fast each weight set learns to fly),
# 32 held-out goals, then the objective: scenario random_goals under eval=gazebo_like,
# 8 repetitions of 20 s, score = pos RMSE [m] + att RMSE [deg] / 30 + 2 x crash rate (minimised;
# no MCAP, no video). Trial 0 is the paper's weights (enqueued).
#
# Time, measured in session 5 on an H200 shared with two ablation sweeps: trial 0 compiles the
# programs (118 s of ~3 min) into the study's persistent cache (multirun/tune/reward_weights/
# jax_cache); each later trial loads them (trial_<k>/compilation.json lists its programs and
# cache hits: 4 of 4) and takes 50-90 s, 6 trials in 470 s. Alone on the GPU, trials train
# faster (474 k env steps/s at best when shared): expect about 10 trials. No new trial starts
# after 500 s (hydra.sweeper.timeout_s); `timeout 575` leaves the report and the tar inside the
# 10-minute cap (a trial cut there is marked FAILED by its missed heartbeat and still counts).
# On a machine still warm from an earlier call the cache is already there, and trial 0's
# compile is saved too.
#
# Resume: rerunning the SAME command continues the study up to N_TRIALS (study.db, SQLite). On
# a fresh machine the study folder is seeded from the committed reports/tune/reward_weights
# (study.db, study.json, the trials' small files), so the study goes on from there; the
# compilation cache does not travel, so the first trial of that command compiles again.
#
# Usage on the device host, from the repo root, after the wheel install line:
#   N_TRIALS=12 bash experiments/tune_gpu.sh
# TUNE_LIMIT_S (575) and TUNE_SWEEP_S (500) shorten it when it shares a command with other work.
# It returns $OUT/tune.tar (the study, its report, every trial's small files: configs, metrics,
# summaries, compilation.json, evaluation tables and plots; no checkpoints, policies or cache)
# and $OUT/hardware.txt.
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
STUDY=multirun/tune/reward_weights
N_TRIALS=${N_TRIALS:-12} TUNE_LIMIT_S=${TUNE_LIMIT_S:-575} TUNE_SWEEP_S=${TUNE_SWEEP_S:-500}
source "$(dirname "$0")/check_env.sh"
require_int N_TRIALS TUNE_LIMIT_S TUNE_SWEEP_S
mkdir -p "$OUT"
if [ ! -f "$STUDY/study.json" ] && [ -f reports/tune/reward_weights/study.json ]; then
  mkdir -p "$STUDY" && cp -r reports/tune/reward_weights/. "$STUDY/"
fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/hardware.txt"
python3 -c "import jax; print('jax', jax.__version__, jax.devices())" >> "$OUT/hardware.txt"
timeout "$TUNE_LIMIT_S" python3 -m multilift.run -m +tune=reward_weights train=paper \
  train.total_env_steps=13107200 train.checkpoint_every=25 train.checkpoint_keep=1 \
  evaluation.episodes=32 hydra.sweeper.objective.repetitions=8 \
  hydra.sweeper.n_trials="$N_TRIALS" hydra.sweeper.timeout_s="$TUNE_SWEEP_S" \
  2>&1 | grep -E "\[HYDRA\]|Trial [0-9]+|\[multilift" | cut -c1-400
python3 -m multilift.report --write-experiment "$STUDY"  # and conf/experiment/tuned_*.yaml
tar cf "$OUT/tune.tar" --exclude=checkpoints --exclude=policy --exclude=tb --exclude=jax_cache \
  -C multirun/tune reward_weights -C "$PWD/conf/experiment" tuned_reward_weights.yaml
tar tf "$OUT/tune.tar" | grep -c . ; ls -la "$OUT"
