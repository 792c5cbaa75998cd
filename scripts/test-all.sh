#!/usr/bin/env bash
# Runs every test: formatting and lints, the header check, the Rust tests
# (unit, integration, real data, the C ABI's own tests) and the C/C++ suite
# (driven by cargo test through CMake: install into a staging prefix,
# find_package, ctest with the sanitizer and valgrind configurations, and the
# pkg-config consumer), the Python binding's tests and the headless Blender
# test of the add-on, then a short fuzzing run of every fuzz target.
# Installs missing apt packages and pinned tools first.
#
# The crate is compiled once in release mode: `cargo build -p meshseq-capi`
# makes target/release/libmeshseq.so and .a, `cargo test --release` reuses
# those compilations, and the CMake package is made from the same files
# (MESHSEQ_PREBUILT_LIB_DIR). Only clippy (a check build) and fuzzing (an
# instrumented build) compile it again.
#
# Usage: scripts/test-all.sh [--quick]
#   --quick  the day-to-day subset: formatting, lints, header check and the
#            Rust tests, without the C/C++ suite and without fuzzing.
# MESHSEQ_FUZZ_SECONDS sets the seconds per fuzz target (default 30; 0 skips
# fuzzing).
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
case "${1:-}" in
  --quick) quick=1 ;;
  "") ;;
  *) echo "usage: $0 [--quick]" >&2; exit 2 ;;
esac

# Step timings, printed at the end (also when a step fails).
names=()
seconds=()
current=""
started=0
finish_step() {
  if [ -n "$current" ]; then
    names+=("$current")
    seconds+=("$(($(date +%s) - started))")
    current=""
  fi
}
step() {
  finish_step
  current="$*"
  started=$(date +%s)
  printf '\n==> %s\n' "$*"
}
report() {
  local status=$?
  finish_step
  printf '\n==> step times\n'
  local total=0 i
  for i in "${!names[@]}"; do
    printf '  %6d s  %s\n' "${seconds[$i]}" "${names[$i]}"
    total=$((total + seconds[i]))
  done
  printf '  %6d s  total\n' "$total"
  [ "$status" -eq 0 ] || printf '\ntest-all: FAILED (exit %d) in the step above\n' "$status" >&2
}
trap report EXIT

step "dependencies"
bash scripts/install-deps.sh

step "formatting"
cargo fmt --all -- --check

step "lints (clippy, every target and feature)"
cargo clippy --locked --workspace --all-targets --all-features -- -D warnings

step "generated header"
bash scripts/check-header.sh

step "build: the C library (target/release/libmeshseq.so, .a) and the CLI"
cargo build --release --locked -p meshseq-capi -p meshseq-cli

export MESHSEQ_PREBUILT_LIB_DIR="$PWD/target/release"
if [ "$quick" -eq 1 ]; then
  step "Rust tests (quick: no C/C++ suite)"
  cargo test --release --locked --workspace -- --skip cmake_package_cpp_suite_and_examples
  exit 0
fi

step "Rust and C/C++ tests"
cargo test --release --locked --workspace

# The Python binding and the Blender add-on, on the library built above
# (Debian's python3 with its numpy, scipy and pytest; Debian's blender).
export MESHSEQ_LIBRARY="$PWD/target/release/libmeshseq.so"
export MESHSEQ_CLI="$PWD/target/release/meshseq"
step "Python binding (pytest)"
/usr/bin/python3 -m pytest -q bindings/python/tests

step "Blender add-on (headless Blender)"
blender -b --factory-startup --python-exit-code 1 --python integrations/blender/test_addon.py

fuzz_seconds=${MESHSEQ_FUZZ_SECONDS:-30}
if [ "$fuzz_seconds" -gt 0 ]; then
  step "fuzzing (${fuzz_seconds}s per target)"
  bash scripts/fuzz.sh "$fuzz_seconds"
fi
