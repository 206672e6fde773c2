# Sourced by the GPU recipes (ablations.sh, paper.sh, tune.sh, bench_seeds_gpu.sh), after
# check_env.sh: the XLA flags of every program they run, set in this one place so that a
# benchmark row times the programs the cells it speaks for trained with. XLA_FLAGS keeps what
# the caller put there and gains --xla_gpu_triton_gemm_any=true (XLA may emit any GEMM through
# its Triton emitter, not only the fusions it picks by default), unless TRITON_GEMM=false.
# The training recipes have set that flag since session 1; bench_seeds_gpu.sh set none before
# session 39, so its earlier rows ran without it (reports/benchmarks.md).
TRITON_GEMM=${TRITON_GEMM:-true}
require_bool TRITON_GEMM
gemm_flag=--xla_gpu_triton_gemm_any=true
if [ "$TRITON_GEMM" = true ] && [[ " ${XLA_FLAGS:-} " != *" $gemm_flag "* ]]; then
  export XLA_FLAGS="${XLA_FLAGS:+$XLA_FLAGS }$gemm_flag"
fi
