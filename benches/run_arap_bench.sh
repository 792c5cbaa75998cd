#!/bin/sh
# Builds and runs the C++ ARAP baselines (cpp_tests/bench/arap_bench.cpp):
# ours (space-time, through the installed C library) against CGAL's
# Surface_mesh_deformation and a libigl-style Eigen SimplicialLLT, on a
# window of a shared sequence. Results: docs/BENCHMARKS.md.
#
#   benches/run_arap_bench.sh [build_dir] [-- arap_bench arguments]
#   arap_bench arguments: [data_dir] [sequence] [k0] [k1] [repeats]
#                          (defaults: ../shared/data samba 6 14 5)
#
# The crate is built by the top-level CMake project (cargo build --release;
# set MESHSEQ_CARGO_TARGET_DIR to reuse a warm cargo target dir).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build/arap-bench"}
[ $# -gt 0 ] && shift
[ "${1:-}" = "--" ] && shift
mkdir -p "$build"
build=$(cd "$build" && pwd)
top_args=""
if [ -n "${MESHSEQ_CARGO_TARGET_DIR:-}" ]; then
  top_args="-DMESHSEQ_CARGO_TARGET_DIR=$MESHSEQ_CARGO_TARGET_DIR"
fi
# shellcheck disable=SC2086
cmake -S "$root" -B "$build/top" -DCMAKE_INSTALL_PREFIX="$build/prefix" $top_args >/dev/null
cmake --build "$build/top"
cmake --install "$build/top" >/dev/null
cmake -S "$root/cpp_tests" -B "$build/cpp" -DCMAKE_PREFIX_PATH="$build/prefix" \
      -DCMAKE_BUILD_TYPE=Release -DMESHSEQ_BENCH=ON >/dev/null
cmake --build "$build/cpp" --target arap_bench --parallel 2
echo "nproc: $(nproc)"
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')"
echo "load average at start: $(cat /proc/loadavg)"
if [ $# -eq 0 ]; then
  set -- "${MESHSEQ_DATA_DIR:-$root/../shared/data}"
fi
"$build/cpp/arap_bench" "$@"
echo "load average at end: $(cat /proc/loadavg)"
