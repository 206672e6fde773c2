#!/usr/bin/env bash
# Every scenario under eval=gazebo_like for the headline policy and the two centralized
# baselines on its task (run= supplies the team and terminations only), seed 0 (the same noise
# seeds and random goals for all three), MCAP logs off to keep the committed folders small:
#   policy     10 repetitions -> reports/policies/paper_accbr_partial_h3/eval/gazebo_like/, with
#              rep0.mp4 of repetition 0 (320x240, 30 fps; docs/evaluation.md "Videos")
#   geometric  3 repetitions  -> reports/baselines/geometric/gazebo_like/
#   nmpc       NMPC_REPETITIONS (3; hover 1) -> reports/baselines/nmpc/gazebo_like/; IPOPT runs
#              on the host (~0.05-0.3 s a 10 ms step on 2 cores), pinned to core CORE (1), niced
# Resumable: a scenario whose summary.json exists is skipped; FORCE=true scores it again (after
# a change of the task or of the crash definition, docs/metrics.md). Settings: CONTROLLERS
# ("policy geometric nmpc"), SCENARIOS (every conf/scenario/*.yaml), RUN (the policy folder),
# FORCE, CORE, DRY_RUN=true (print the command lines, run nothing), POLICY_LAYOUT (empty: the
# scenario's team layout; `default` flies the policy on the regular polygon instead, e.g. the one
# a policy was trained on, into $RUN/eval/gazebo_like_layout_<layout>/). On a CPU.
set -euo pipefail
RUN=${RUN:-reports/policies/paper_accbr_partial_h3}
ALL=$(for f in "$(dirname "$0")"/../conf/scenario/*.yaml; do basename "$f" .yaml; done)
CONTROLLERS=${CONTROLLERS:-"policy geometric nmpc"} SCENARIOS=${SCENARIOS:-$ALL}
FORCE=${FORCE:-false} CORE=${CORE:-1} DRY_RUN=${DRY_RUN:-false}
NMPC_REPETITIONS=${NMPC_REPETITIONS:-3} POLICY_LAYOUT=${POLICY_LAYOUT:-}
source "$(dirname "$0")/check_env.sh"
require_int NMPC_REPETITIONS
[ -z "$POLICY_LAYOUT" ] || require_among POLICY_LAYOUT "$POLICY_LAYOUT" default hardware
require_among CONTROLLERS "$CONTROLLERS" policy geometric nmpc
require_among SCENARIOS "$SCENARIOS" $ALL
require_bool FORCE DRY_RUN
if ! [[ "$CORE" =~ ^[0-9]+$ ]]; then echo "CORE=$CORE must be a core number" >&2; exit 2; fi

eval_command() {  # eval_command <controller> <scenario>: sets out and cmd
  local reps=3
  case "$1" in
  policy)
    out=$RUN/eval/gazebo_like/$2 layout=()
    if [ -n "$POLICY_LAYOUT" ]; then
      out=$RUN/eval/gazebo_like_layout_$POLICY_LAYOUT/$2 layout=("++scenario.team.layout=$POLICY_LAYOUT")
    fi
    cmd=(python3 -m multilift.eval "run=\"$RUN\"" scenario="$2" eval=gazebo_like repetitions=10
      seed=0 mcap=false video=true video_width=320 video_height=240 video_fps=30 "${layout[@]}"
      "out=\"$out\"") ;;
  geometric)
    out=reports/baselines/geometric/gazebo_like/$2
    cmd=(python3 -m multilift.eval controller=geometric "run=\"$RUN\"" scenario="$2"
      eval=gazebo_like repetitions=$reps seed=0 mcap=false "out=\"$out\"") ;;
  nmpc)
    reps=$NMPC_REPETITIONS
    [ "$2" = hover ] && reps=1
    out=reports/baselines/nmpc/gazebo_like/$2
    cmd=(taskset -c "$CORE" nice -n 10 python3 -m multilift.eval controller=nmpc "run=\"$RUN\""
      scenario="$2" eval=gazebo_like repetitions=$reps seed=0 mcap=false video=false
      "out=\"$out\"") ;;
  esac
}

for controller in $CONTROLLERS; do
  for scenario in $SCENARIOS; do
    eval_command "$controller" "$scenario"
    if [ "$FORCE" != true ] && [ -f "$out/summary.json" ]; then continue; fi
    if [ "$DRY_RUN" = true ]; then echo "${cmd[*]}"; else "${cmd[@]}"; fi
  done
done
