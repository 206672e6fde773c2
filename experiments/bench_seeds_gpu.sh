#!/usr/bin/env bash
# Issue 19 benchmark rows (seeds in one program; deterministic mode's cost), one GPU, from the
# repo root on the device host after the wheel install. Three commands on one warm machine,
# each under the 10-minute cap (every row compiles its own program, about 1-2 minutes on an
# H100; the persistent compile cache, ~/.cache/multilift_jax, lets b and c reuse a's baseline):
#   bash experiments/bench_seeds_gpu.sh a   # 1 and 2 seeds x 4,096 envs; one seed at 4,096, 16,384
#   bash experiments/bench_seeds_gpu.sh b   # 3 and 4 seeds x 4,096 envs; one seed at 4,096
#   bash experiments/bench_seeds_gpu.sh c   # b's 3-seed and baseline rows without, then with
#                                           # train.deterministic (two processes: XLA reads its
#                                           # flags once; after b the first loads from the cache)
#   bash experiments/bench_seeds_gpu.sh d   # a cell's evaluation: 1 and 3 seeds as one program
#                                           # and one by one (setpoint, 20 s, 10 repetitions)
#   bash experiments/bench_seeds_gpu.sh e   # 3 seeds x 4,096 envs, train.critic_samples
#                                           # per_agent and per_state
# Rows: $OUT/bench_seeds_<a|b|c|e>/bench_seeds_gpu[_deterministic].{json,md}, d's
# $OUT/bench_seeds_d/bench_eval_gpu.{json,md}, rewritten as each row finishes (since session
# 31), so a command cut at its limit still returns the rows it measured. DTYPE=bfloat16
# times bf16 networks (the issue's 0.90 M / 1.27 M one-seed numbers are bf16 rows).
# Memory: one paper seed at 4,096 envs compiles to 15.8 GiB of float32 temporaries
# (reports/benchmarks.md), S seeds to about S times that: 4 seeds need more than JAX's default
# 75 % preallocation of an 80 GB card, hence the fraction below (MICROBATCHES=2 halves them).
set -eu
source "$(dirname "$0")/check_env.sh"
source "$(dirname "$0")/xla_flags.sh"  # TRITON_GEMM=false: without the suite's GEMM flag
export XLA_PYTHON_CLIENT_MEM_FRACTION=${MEM_FRACTION:-0.95}
out=${OUT:-/tmp}
common=(--teams --train-envs --memory-teams --seeds-envs 4096 --seeds-dtype "${DTYPE:-float32}"
  --seeds-microbatches "${MICROBATCHES:-1}")
modes=("")  # one process per mode, each with its own rows file
case "${1:-}" in
a) args=(--seeds 1 2 --seeds-single-envs 4096 16384) ;;
b) args=(--seeds 3 4 --seeds-single-envs 4096) ;;
c) args=(--seeds 3 --seeds-single-envs 4096) modes=("" --deterministic) ;;
d) common=(--teams --train-envs --memory-teams) args=(--eval-seeds 1 3) ;;
e) args=(--seeds 3 --seeds-single-envs --seeds-critic-samples per_agent per_state) ;;
*)
  echo "usage: bash experiments/bench_seeds_gpu.sh a|b|c|d|e" >&2
  exit 2
  ;;
esac
deadline=$((SECONDS + 590))
for mode in "${modes[@]}"; do
  left=$((deadline - SECONDS))
  if ((left <= 0)); then echo "bench_seeds_gpu.sh: no time left for mode '$mode'" >&2; exit 124; fi
  # shellcheck disable=SC2086  # an empty mode adds no argument
  timeout "$left" python3 -m multilift.bench "${common[@]}" "${args[@]}" $mode \
    --out "$out/bench_seeds_$1" 2>&1 | grep -v -i -E "warn|absl"
done
