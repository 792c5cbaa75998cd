#!/usr/bin/env bash
# Runs every test: formatting and lints, the header check, the Rust tests
# (unit, integration, real data) and the C/C++ suite (driven by cargo test
# through CMake: install into a staging prefix, find_package, ctest, and the
# pkg-config consumer). Installs missing apt packages and pinned tools first.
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
