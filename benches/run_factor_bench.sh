#!/usr/bin/env bash
# Factorisation benchmark: meshseq (faer) vs CHOLMOD (supernodal, OpenBLAS)
# vs Eigen SimplicialLLT, on the space-time systems of ../shared/data.
#
#   benches/run_factor_bench.sh [sequence ...]        (default: all three)
#
# Environment: CARGO_TARGET_DIR (as for any cargo command), MESHSEQ_BENCH_RUNS
# (repetitions, default 5), MESHSEQ_BENCH_STUDY=1 (also time every ordering
# and parallel variant of meshseq), CARGO_PROFILE (default "bench"; "test"
# reuses the test profile's optimised dependencies).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
work="$(mktemp -d "${TMPDIR:-/tmp}/meshseq-factor-bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT

# CHOLMOD must run on OpenBLAS, not the reference BLAS.
blas="$(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3 || true)"
case "$blas" in
  *openblas*) ;;
  *)
    echo "libblas.so.3 is $blas; selecting OpenBLAS" >&2
    update-alternatives --set libblas.so.3-x86_64-linux-gnu \
      /usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3
    update-alternatives --set liblapack.so.3-x86_64-linux-gnu \
      /usr/lib/x86_64-linux-gnu/openblas-pthread/liblapack.so.3
    ;;
esac

gcc -O2 -o "$work/cholmod_bench" "$here/cholmod_bench.c" -lcholmod -lm
g++ -O2 -I/usr/include/eigen3 -o "$work/eigen_bench" "$here/eigen_bench.cpp"
echo "CHOLMOD links: $(ldd "$work/cholmod_bench" | awk '/blas|lapack/ {print $1 " -> " $3}' | tr '\n' ' ')"
echo "  libblas.so.3 -> $(readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3)"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')"

cd "$root"
MESHSEQ_CHOLMOD_BENCH="$work/cholmod_bench" \
MESHSEQ_EIGEN_BENCH="$work/eigen_bench" \
MESHSEQ_BENCH_OUT="$work" \
  cargo bench --profile "${CARGO_PROFILE:-bench}" --bench factor -- "$@"
