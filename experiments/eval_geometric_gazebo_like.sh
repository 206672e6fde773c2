#!/usr/bin/env bash
# Issue 7: the centralized geometric baseline under eval=gazebo_like on every scenario, on the
# paper policy's task (run= supplies team and terminations only), 3 repetitions each (2-core CPU;
# MCAP logs off to keep the committed folder small).
# Issue 18: scenarios end on a physical crash (eval.terminations=physical, the default), RMSE
# over the whole scenario; real-flight scenarios fly the hardware basket (team.layout).
set -euo pipefail
run=reports/policies/paper_accbr_partial_h3
for scenario in setpoint hover random_goals load_mismatch failure failure_commands heterogeneous figure_eight; do
  python -m multilift.eval controller=geometric run=$run scenario=$scenario eval=gazebo_like \
    repetitions=3 seed=0 mcap=false out=reports/baselines/geometric/gazebo_like/$scenario
done
