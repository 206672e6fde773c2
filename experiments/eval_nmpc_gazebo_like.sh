#!/usr/bin/env bash
# Issue 7: the centralized NMPC baseline (controller=nmpc, default NmpcConfig) under
# eval=gazebo_like on the paper policy's task (run= supplies team and terminations only).
# IPOPT runs on the host, ~0.05-0.3 s per 10 ms policy step on the shared 2-core CPU, so one
# evaluation process at a time, pinned to one core and niced. Items are scenario:repetitions
# (seed 0: the same noise seeds, and random goals, as the geometric baseline's 3 repetitions).
# MCAP logs and videos off to keep the folder small. One scenario: SCENARIOS=hover:1 <this>.
# Issue 18: scenarios end on a physical crash (eval.terminations=physical, the default), RMSE
# over the whole scenario; real-flight scenarios fly the hardware basket (team.layout).
set -euo pipefail
run=reports/policies/paper_accbr_partial_h3
default="hover:1 random_goals:3 setpoint:3 load_mismatch:3 figure_eight:3 failure:3 failure_commands:3 heterogeneous:3"
for item in ${SCENARIOS:-$default}; do
  scenario=${item%%:*} reps=${item##*:}
  taskset -c "${CORE:-1}" nice -n 10 python -m multilift.eval controller=nmpc run=$run \
    scenario=$scenario eval=gazebo_like repetitions=$reps seed=0 mcap=false video=false \
    out=reports/baselines/nmpc/gazebo_like/$scenario
done
