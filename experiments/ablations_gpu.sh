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
# SEEDS=1 halves it; ABLATIONS="action_space critic" runs a subset; EXTRA="key=value ..." adds
# overrides to every sweep (e.g. EXTRA="train=tiny ..." for a dry run on a CPU).
#
# Resumable: rerun the same command until it prints no "interrupted"/"new" cell. Finished cells
# are skipped, the interrupted one resumes from its last checkpoint (every 5 iterations), failed
# ones are skipped (RETRY=true retries them). Sweep folders live in runs/ablations/<ablation>
# (kept while the device machine stays warm); on a fresh machine they are seeded from the
# committed reports/<ablation>/cells/, so only unfinished cells start again.
#
# Usage on the device host, from the repo root (after the wheel install line):
#   bash experiments/ablations_gpu.sh            # results: $OUT/reports/<ablation>/ (commit them)
set -u
export PYTHONUNBUFFERED=1 XLA_FLAGS="--xla_gpu_triton_gemm_any=true"
export JAX_COMPILATION_CACHE_DIR=runs/jax_cache JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0
BUDGET=${BUDGET:-26214400}
SEEDS=${SEEDS:-2}
RETRY=${RETRY:-false}
LIMIT_S=${LIMIT_S:-540}          # leaves the rest of a 10-minute command for the report
ABLATIONS=${ABLATIONS:-"action_space observation critic history team_size"}
OUT=${OUT:-.}
end=$((SECONDS + LIMIT_S))
nvidia-smi --query-gpu=name,memory.total --format=csv,noheader
for ablation in $ABLATIONS; do
  sweep=runs/ablations/$ablation
  mkdir -p "$sweep"
  if [ -d "reports/$ablation/cells" ]; then cp -rn "reports/$ablation/cells/." "$sweep/"; fi
  left=$((end - SECONDS))
  if [ "$left" -le 60 ]; then echo "[ablations_gpu] time is up before $ablation"; break; fi
  timeout --signal=INT --kill-after=30 "$left" python3 -m multilift.run +ablation="$ablation" \
    ablation.seeds="$SEEDS" ablation.budget_env_steps="$BUDGET" ablation.retry_failed="$RETRY" \
    train.checkpoint_every=5 hydra.sweep.dir="$sweep" ${EXTRA:-} 2>&1 \
    | grep -v -i -E "warn|absl|it/s\]|step/s\]" | grep -E "^\[multilift|seed=|cells in|Error"
done
python3 -m multilift.report --out reports --baseline geometric=reports/baselines/geometric/gazebo_like \
  --baseline nmpc=reports/baselines/nmpc/gazebo_like runs/ablations/* | tail -3
if [ "$OUT" != "." ]; then
  mkdir -p "$OUT/reports"
  for ablation in $ABLATIONS; do
    if [ -d "reports/$ablation" ]; then cp -r "reports/$ablation" "$OUT/reports/"; fi
  done
fi
