#!/usr/bin/env bash
# `make report`: rebuild every report under reports/ from the files committed beside it.
# - reports/policies/paper_accbr_partial_h3 (the headline) and paper_bf16_157M (session 2):
#   their learning curves (PNG + CSV) from their metrics.csv;
# - reports/policies/precision_f32_vs_bf16.png: the session-2 run beside the session-1 float32
#   run; reports/policies/advantage_filter_0_vs_0.5.png: the session-2 run beside the
#   no-filter run;
# - reports/scenarios_gazebo_like.md: the headline policy's gazebo_like scenarios beside the
#   baselines (the same plant: the scenarios' layouts, the physical crash definition), with the
#   spread over its three seeds; scenarios_gazebo_like_bf16_157M.md: the session-2 policy the
#   same way;
#   scenarios_gazebo_like_trained_layout.md: the session-2 policy on the polygon it was trained
#   on (no baselines: they flew the basket); scenarios_gazebo_like_f32_52M.md: the session-1
#   policy, evaluated before the crash definition changed (its header says so; no baselines);
# - reports/<ablation>/: table.md, table.csv and figures from reports/<ablation>/cells/, the small
#   files of the sweep cells (copied there when the report was first built from the sweep folder,
#   see experiments/ablations.sh), with a row per committed baseline (reports/baselines/,
#   N = 3) on each table's scenarios, and notes.md (the reading, by hand) at the end of table.md;
#   verdicts.csv, a row per paper claim (multilift/report/claims.py), also under table.md;
# - reports/README.md: its "Verdicts" section, from every reports/<ablation>/verdicts.csv.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PY:-python3}
folders=(reports/policies/paper_accbr_partial_h3 reports/policies/paper_bf16_157M)
for ablation in action_space observation critic history team_size; do
  if [ -d "reports/$ablation/cells" ]; then
    folders+=("reports/$ablation/cells")
  fi
done
baselines=(--baseline geometric=reports/baselines/geometric/gazebo_like
           --baseline nmpc=reports/baselines/nmpc/gazebo_like)
"$PY" -m multilift.report --out reports "${baselines[@]}" "${folders[@]}"
"$PY" -m multilift.report --compare reports/policies/precision_f32_vs_bf16.png \
  reports/policies/paper_f32_52M reports/policies/paper_bf16_157M
"$PY" -m multilift.report --compare reports/policies/advantage_filter_0_vs_0.5.png \
  reports/policies/paper_filter0_78M reports/policies/paper_bf16_157M
for study in reports/tune/*/; do  # Optuna studies: report/ and conf/experiment/tuned_<study>.yaml
  if [ -f "$study/study.json" ]; then "$PY" -m multilift.report --write-experiment "$study"; fi
done
headline=reports/policies/paper_accbr_partial_h3  # its seeds 0 and 1 beside the committed 2
"$PY" -m multilift.report.scenarios --out reports/scenarios_gazebo_like.md \
  --policy $headline/eval/gazebo_like "${baselines[@]}" --seeds $headline/eval/gazebo_like \
  $headline/seeds/seed=0/eval/gazebo_like $headline/seeds/seed=1/eval/gazebo_like
"$PY" -m multilift.report.scenarios --out reports/scenarios_gazebo_like_bf16_157M.md \
  --policy reports/policies/paper_bf16_157M/eval/gazebo_like "${baselines[@]}"
"$PY" -m multilift.report.scenarios --out reports/scenarios_gazebo_like_trained_layout.md \
  --policy reports/policies/paper_bf16_157M/eval/gazebo_like_layout_default
"$PY" -m multilift.report.scenarios --out reports/scenarios_gazebo_like_f32_52M.md \
  --policy reports/policies/paper_f32_52M/eval/gazebo_like
"$PY" -m multilift.report.compute_claims reports/compute  # the computation claims' verdicts
"$PY" -m multilift.report.verdicts --reports reports  # README.md's "Verdicts" from the tables
