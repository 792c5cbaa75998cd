#!/usr/bin/env bash
# Spectrum benchmark: `meshseq spectrum` vs Spectra 1.0 over CHOLMOD
# (benches/spectra_bench.cpp; Debian libspectra-dev, libsuitesparse-dev) and
# vs SciPy eigsh (ARPACK + SuperLU, Debian python3-scipy) for the k smallest
# pairs of -W phi = lambda M phi, beta = 1, on the shared sequences; all end
# to end from W and M (the factorisation included), the same shift, residuals
# measured the same way. MESHSEQ_SKIP_SCIPY=1 leaves SciPy out (minutes per
# case).
#
#   benches/run_spectrum_bench.sh K sequence ...
#
# Prints the machine load before and after each run. Needs a release build
# of the CLI (cargo build --release -p meshseq-cli). MESHSEQ_SCIPY_TOL sets
# eigsh's tol (default 0, ARPACK's machine precision).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
data="${MESHSEQ_DATA_DIR:-$root/../shared/data}"
bin="${CARGO_TARGET_DIR:-$root/target}/release/meshseq"
py=/usr/bin/python3
k="$1"
shift
work="$(mktemp -d "${TMPDIR:-/tmp}/meshseq-spectrum-bench.XXXXXX")"
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')"
g++ -O2 -DNDEBUG -I/usr/include/eigen3 -I/usr/include/suitesparse \
  -o "$work/spectra_bench" "$here/spectra_bench.cpp" -lcholmod
# compare LABEL OTHER_JSON SECONDS_KEY: meshseq's time over the other
# solver's (its SECONDS_KEY) and how closely the eigenvalues past the kernel
# agree; meshseq's report is $report.
compare() {
  $py - "$report" "$2" "$1" "$3" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
label, key = sys.argv[3], sys.argv[4]
dev = max(abs(a - b) / max(abs(b), 1e-300) for a, b in zip(r["eigenvalues"][1:], s["eigenvalues"][1:]))
print(f"ratio meshseq / {label} = {r['seconds']['spectrum_total'] / s[key]:.3f}; "
      f"eigenvalues (past the kernel) agree to {dev:.1e} relative")
PY
}
for name in "$@"; do
  echo "== $name, k = $k"
  report="$work/$name-spectrum/report.json"
  "$bin" laplacian "$data/$name" --beta 1 --out "$work/$name.mtx" > /dev/null
  echo "load before meshseq: $(uptime)"
  "$bin" spectrum "$data/$name" --k "$k" --beta 1 --out "$work/$name-spectrum"
  echo "load after meshseq:  $(uptime)"
  sigma="$($py -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['sigma']))" "$work/$name-spectrum/report.json")"
  $py - "$work/$name-spectrum/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["seconds"]
print(f"meshseq: n = {r['unknowns']}, spectrum {s['spectrum_total']:.2f} s (factor {s['factor']:.2f}, "
      f"solve {s['solve']:.2f}, basis {s['basis']:.2f}, final {s['final']:.2f}); "
      f"{r['steps']} steps, {r['restarts']} restarts, {r['solves']} solves; "
      f"max residual {r['max_residual']:.2e}, orthonormality {r['orthonormality_error']:.2e}")
PY
  echo "load before Spectra: $(uptime)"
  "$work/spectra_bench" "$work/$name.mtx" "$work/$name.mass.mtx" "$k" "$sigma" 1e-10 \
    > "$work/$name-spectra.json"
  echo "load after Spectra:  $(uptime)"
  $py - "$work/$name-spectra.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"Spectra {s['spectra']} + CHOLMOD (ncv {s['ncv']}, tol {s['tol']:g}): {s['seconds']:.2f} s "
      f"(factor {s['factor_seconds']:.2f}, {s['solves']} solves {s['solve_seconds']:.2f}, "
      f"{s['iterations']} restarts); max residual {s['max_residual']:.2e}, "
      f"orthonormality {s['orthonormality_error']:.2e}")
PY
  compare Spectra "$work/$name-spectra.json" seconds
  [ "${MESHSEQ_SKIP_SCIPY:-0}" = 1 ] && continue
  echo "load before scipy: $(uptime)"
  $py "$here/spectrum_scipy.py" "$work/$name.mtx" "$work/$name.mass.mtx" "$k" "$sigma" 1 "${MESHSEQ_SCIPY_TOL:-0}" > "$work/$name-scipy.json"
  echo "load after scipy:  $(uptime)"
  $py - "$work/$name-scipy.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"scipy {s['scipy']} (tol {s['tol']:g}): {s['median_seconds']:.2f} s; "
      f"max residual {s['max_residual']:.2e}, orthonormality {s['orthonormality_error']:.2e}")
PY
  compare scipy "$work/$name-scipy.json" median_seconds
done
