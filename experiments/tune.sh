#!/usr/bin/env bash
# The reward-weight study (reports/tune/reward_weights/, conf/tune/reward_weights.yaml) on the
# 3-MAV paper task: each trial trains train=paper for 13,107,200 env steps (25 iterations), then
# scores random_goals under eval=gazebo_like, 8 repetitions of 20 s: pos RMSE [m] + att RMSE
# [deg] / 30 + 2 x crash rate (minimised). Trial 0 is the paper's weights. One command of ~9.5
# minutes on one GPU: about 10 trials alone, 6 beside two ablation sweeps (session 5).
#
# Resumable: rerunning continues the study up to N_TRIALS (study.db, SQLite); on a fresh machine
# the study folder is seeded from the committed reports/tune/reward_weights. Trial 0 compiles the
# programs into the study's persistent cache (multirun/tune/reward_weights/jax_cache), later
# trials load them; the cache does not travel.
#
# Settings: N_TRIALS (12), TUNE_LIMIT_S (575: the command's limit), TUNE_SWEEP_S (500: no new
# trial starts after it); a trial cut at the limit is marked FAILED by its missed heartbeat.
# DRY_RUN=true prints the study's command line and runs nothing.
# Returns $OUT/tune.tar (the study, its report, every trial's small files; no checkpoints,
# policies or cache) and $OUT/hardware.txt.
#   N_TRIALS=12 bash experiments/tune.sh
set -u
export PYTHONUNBUFFERED=1
STUDY=multirun/tune/reward_weights
N_TRIALS=${N_TRIALS:-12} TUNE_LIMIT_S=${TUNE_LIMIT_S:-575} TUNE_SWEEP_S=${TUNE_SWEEP_S:-500}
DRY_RUN=${DRY_RUN:-false} OUT=${OUT:-.}
source "$(dirname "$0")/check_env.sh"
source "$(dirname "$0")/xla_flags.sh"
require_int N_TRIALS TUNE_LIMIT_S TUNE_SWEEP_S
require_bool DRY_RUN
cmd=(python3 -m multilift.run -m +tune=reward_weights train=paper
  train.total_env_steps=13107200 train.checkpoint_every=25 train.checkpoint_keep=1
  evaluation.episodes=32 hydra.sweeper.objective.repetitions=8
  hydra.sweeper.n_trials="$N_TRIALS" hydra.sweeper.timeout_s="$TUNE_SWEEP_S")
if [ "$DRY_RUN" = true ]; then echo "${cmd[*]}"; exit 0; fi
mkdir -p "$OUT"
if [ ! -f "$STUDY/study.json" ] && [ -f reports/tune/reward_weights/study.json ]; then
  mkdir -p "$STUDY" && cp -r reports/tune/reward_weights/. "$STUDY/"
fi
nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader > "$OUT/hardware.txt"
python3 -c "import jax; print('jax', jax.__version__, jax.devices())" >> "$OUT/hardware.txt"
timeout "$TUNE_LIMIT_S" "${cmd[@]}" 2>&1 | grep -E "\[HYDRA\]|Trial [0-9]+|\[multilift" | cut -c1-400
python3 -m multilift.report --write-experiment "$STUDY"  # and conf/experiment/tuned_*.yaml
tar cf "$OUT/tune.tar" --exclude=checkpoints --exclude=policy --exclude=tb --exclude=jax_cache \
  -C multirun/tune reward_weights -C "$PWD/conf/experiment" tuned_reward_weights.yaml
tar tf "$OUT/tune.tar" | grep -c . ; ls -la "$OUT"
