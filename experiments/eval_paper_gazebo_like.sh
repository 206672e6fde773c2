#!/usr/bin/env bash
# Issue 4 "real evaluation": the committed paper-configuration policy under eval=gazebo_like on
# every implemented scenario, 10 repetitions each (run on the 2-core CPU; MCAP logs off to keep
# the committed folder small — rerun with mcap=true to get one file per repetition). Each run
# also renders repetition 0 to rep0.mp4 (320x240, 30 fps; video=true is the default; software
# rendering through Mesa's EGL on the CPU host, see README "Videos").
# Issue 18: scenarios end on a physical crash (eval.terminations=physical, the default), RMSE
# over the whole scenario; real-flight scenarios fly the hardware basket (team.layout).
set -euo pipefail
run=reports/policies/paper_accbr_partial_h3
for scenario in setpoint hover random_goals load_mismatch failure failure_commands heterogeneous figure_eight; do
  python -m multilift.eval run=$run scenario=$scenario eval=gazebo_like repetitions=10 seed=0 \
    mcap=false video=true video_width=320 video_height=240 video_fps=30 \
    out=$run/eval/gazebo_like/$scenario
done
