#!/usr/bin/env bash
# Issue 7: the centralized NMPC baseline (controller=nmpc, default NmpcConfig) under
# eval=gazebo_like on the paper policy's task (run= supplies team and terminations only),
# 1 repetition per scenario (IPOPT runs on the host, ~0.1-0.4 s per 10 ms policy step on the
# shared 2-core CPU; one core each). MCAP logs and videos off to keep the folder small.
set -euo pipefail
run=reports/policies/paper_accbr_partial_h3
for scenario in ${SCENARIOS:-setpoint load_mismatch figure_eight failure heterogeneous}; do
  taskset -c "${CORE:-1}" python -m multilift.eval controller=nmpc run=$run scenario=$scenario \
    eval=gazebo_like repetitions=1 seed=0 mcap=false video=false \
    out=reports/baselines/nmpc/gazebo_like/$scenario
done
