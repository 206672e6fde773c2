#!/usr/bin/env bash
# reports/policies/paper_f32_52M (session 1; superseded by paper_accbr_partial_h3): trained on one NVIDIA H200 (device lease), then the
# small files copied from the run folder into the report folder and evaluated again on the CPU.
set -euo pipefail
python -m multilift.run train=paper train.total_env_steps=52428800 train.checkpoint_every=25 \
  evaluation.episodes=100 hydra.run.dir=/tmp/paper
python -m multilift.eval run=reports/policies/paper_f32_52M scenario=random_goals eval=clean \
  repetitions=100 seed=1000003 mcap=false out=reports/policies/paper_f32_52M/eval/clean/random_goals
python -m multilift.report reports/policies/paper_f32_52M
