#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 60) from its committed seed
# corpus, with AddressSanitizer. cargo-fuzz needs nightly-only compiler flags;
# RUSTC_BOOTSTRAP=1 lets the stable toolchain accept them (this script only).
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/../fuzz"

CARGO_FUZZ_VERSION=0.13.2
if [ "$(cargo fuzz --version 2>/dev/null || true)" != "cargo-fuzz $CARGO_FUZZ_VERSION" ]; then
  cargo install cargo-fuzz --version "=$CARGO_FUZZ_VERSION" --locked --quiet
fi

seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <(cargo fuzz list)

export RUSTC_BOOTSTRAP=1
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t"
  # Work on a scratch copy so the committed seeds stay small.
  work=$(mktemp -d)
  cp -r "corpus/$t/." "$work/"
  echo "fuzz: $t for ${seconds}s"
  log="$work.log"
  status=0
  cargo fuzz run -O "$t" "$work" -- -max_total_time="$seconds" -print_final_stats=1 >"$log" 2>&1 || status=$?
  grep -E '^(stat::number_of_executed_units|stat::new_units_added|Done|==[0-9]+==|SUMMARY|thread .* panicked)' "$log" || true
  [ "$status" -eq 0 ] || tail -60 "$log" >&2
  rm -rf "$work" "$log"
  if [ "$status" -ne 0 ]; then
    echo "fuzz: $t FAILED (artifacts in fuzz/artifacts/$t)" >&2
    exit 1
  fi
done
echo "fuzz: all targets passed"
