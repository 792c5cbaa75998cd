#!/usr/bin/env bash
# Fails when include/meshseq.h is not what cbindgen generates from capi/ now,
# or when it exports a name outside the meshseq_/MESHSEQ_ namespace.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
cbindgen --quiet --config capi/cbindgen.toml --crate meshseq-capi --output "$tmp"
if ! cmp -s "$tmp" include/meshseq.h; then
  echo "check-header: include/meshseq.h is stale; regenerate it with" >&2
  echo "  cbindgen --config capi/cbindgen.toml --crate meshseq-capi --output include/meshseq.h" >&2
  diff -u include/meshseq.h "$tmp" | head -40 >&2 || true
  exit 1
fi
stray=$(grep -E '^#define [A-Za-z_]+|^typedef|^[a-z].*\(' include/meshseq.h \
  | grep -vE 'MESHSEQ_|meshseq_' || true)
if [ -n "$stray" ]; then
  echo "check-header: names outside the meshseq namespace:" >&2
  echo "$stray" >&2
  exit 1
fi
echo "check-header: include/meshseq.h is up to date"
