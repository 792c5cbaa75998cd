#!/usr/bin/env bash
# Installs what the tests need on Debian 12: the apt packages (when missing)
# and the pinned cbindgen. Safe to run again; does nothing when all is there.
set -euo pipefail

CBINDGEN_VERSION=0.29.4
APT_PACKAGES=(
  build-essential cmake pkg-config valgrind
  libopenmesh-dev libcgal-dev libeigen3-dev libgtest-dev
  libsuitesparse-dev libopenblas-dev
  python3-numpy python3-scipy python3-pytest blender
)

sudo_if_needed() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi
}

missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  sudo_if_needed apt-get update -qq
  sudo_if_needed env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if command -v rustup >/dev/null 2>&1; then
  rustup component list --installed 2>/dev/null | grep -q '^rustfmt' || rustup component add rustfmt
  rustup component list --installed 2>/dev/null | grep -q '^clippy' || rustup component add clippy
fi

if [ "$(cbindgen --version 2>/dev/null || true)" != "cbindgen $CBINDGEN_VERSION" ]; then
  echo "install-deps: installing cbindgen $CBINDGEN_VERSION"
  cargo install cbindgen --version "=$CBINDGEN_VERSION" --locked --quiet
fi
