#!/usr/bin/env bash
# Smoothing quality benchmark (docs/BENCHMARKS.md, "Smoothing quality"):
# clean sequences plus noise, RMS error to the clean sequence in mean edge
# lengths for space-time smoothing and three baselines (per-frame implicit
# fairing, a temporal Gaussian of each trajectory, and both), each at the
# best point of its grid.
#
#   benches/run_smoothing_quality.sh [NOISE,...] [extra meshseq arguments]
#
# NOISE defaults to iid:0.1,iid:0.3,normals:0.3,rigid:0.3. Two runs: the bar
# and elastic-cow (all 24 frames) with the full grids (the CLI's defaults,
# written out), then the first 10 frames of samba and horse-gallop with
# smaller space-time and fairing grids (each of their steps costs about
# three times as much). Each run prints its Markdown tables to stdout
# (progress to stderr) and writes every grid point to
# smoothing-quality-<run>-<noise>.json in the current folder. Needs a release
# build of the CLI (cargo build --release -p meshseq-cli) and the shared data
# (MESHSEQ_DATA_DIR, default ../shared/data next to the repository).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
data="${MESHSEQ_DATA_DIR:-$root/../shared/data}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/meshseq"
noise="${1:-iid:0.1,iid:0.3,normals:0.3,rigid:0.3}"
shift || true
tag="${noise//[:,]/_}"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'); load before: $(uptime)"
"$bin" smoothing-quality --data "$data" \
  --cases bar,elastic-cow \
  --noise "$noise" \
  --strengths 0.02,0.05,0.1 --betas 0.1,1 --steps 4 \
  --fairing-strengths 0.01,0.02,0.05,0.1,0.2,0.35,0.5,1 \
  --sigmas 0.3,0.4,0.5,0.75,1,1.5,2,3,4 \
  --seed 1 \
  --json "smoothing-quality-small-$tag.json" "$@"
echo "load between: $(uptime)"
"$bin" smoothing-quality --data "$data" \
  --cases samba:10,horse-gallop:10 \
  --noise "$noise" \
  --strengths 0.02,0.05 --betas 0.1,1 --steps 3 \
  --fairing-strengths 0.01,0.02,0.05,0.1,0.2,0.5 \
  --sigmas 0.3,0.4,0.5,0.75,1,1.5,2,3,4 \
  --seed 1 \
  --json "smoothing-quality-large-$tag.json" "$@"
echo "load after: $(uptime)"
