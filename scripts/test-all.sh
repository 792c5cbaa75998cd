#!/usr/bin/env bash
# Runs every test: formatting and lints, the header check, the Rust tests
# (unit, integration, real data) and the C/C++ suite (driven by cargo test
# through CMake: install into a staging prefix, find_package, ctest with the
# sanitizer and valgrind configurations, and the pkg-config consumer), then a
# short fuzzing run of every fuzz target. Installs missing apt packages and
# pinned tools first. MESHSEQ_FUZZ_SECONDS sets the seconds per fuzz target
# (default 60; 0 skips fuzzing).
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "dependencies"
bash scripts/install-deps.sh

step "formatting and lints"
cargo fmt --all -- --check
cargo clippy --locked --workspace --all-targets -- -D warnings

step "generated header"
bash scripts/check-header.sh

step "Rust and C/C++ tests"
cargo test --release --locked --workspace

fuzz_seconds=${MESHSEQ_FUZZ_SECONDS:-60}
if [ "$fuzz_seconds" -gt 0 ]; then
  step "fuzzing (${fuzz_seconds}s per target)"
  bash scripts/fuzz.sh "$fuzz_seconds"
fi
