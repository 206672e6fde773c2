#!/usr/bin/env bash
# Issue 7: the centralized geometric baseline under eval=gazebo_like on every scenario, on the
# paper policy's task (run= supplies team and terminations only), 3 repetitions each (2-core CPU;
# MCAP logs off to keep the committed folder small).
set -euo pipefail
run=reports/policies/paper_accbr_partial_h3
for scenario in setpoint hover random_goals load_mismatch failure heterogeneous figure_eight; do
  python -m multilift.eval controller=geometric run=$run scenario=$scenario eval=gazebo_like \
    repetitions=3 seed=0 mcap=false out=reports/baselines/geometric/gazebo_like/$scenario
done
