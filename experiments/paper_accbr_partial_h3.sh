#!/usr/bin/env bash
# reports/policies/paper_accbr_partial_h3 (session 2): the paper configuration with bf16 networks,
# trained on one NVIDIA H100 80GB HBM3 (device lease, jax 0.11.2) in one device command:
#   bash experiments/gpu_session2.sh train 157286400 440
# which runs the line below in /tmp/paper_bf16 and copies the small files back; then, on the CPU:
set -euo pipefail
python -m multilift.run train=paper train.network_dtype=bfloat16 train.total_env_steps=157286400 \
  train.checkpoint_every=10 evaluation.episodes=100 evaluation.every=50 hydra.run.dir=/tmp/paper_bf16
# copy command.txt config.yaml metrics.csv summary.json train_config.json untrained_eval.json policy/
# into reports/policies/paper_accbr_partial_h3/, then rebuild its curves and the precision comparison:
python -m multilift.report --compare reports/policies/precision_f32_vs_bf16.png \
  reports/policies/paper_f32_52M reports/policies/paper_accbr_partial_h3
