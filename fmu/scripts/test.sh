#!/usr/bin/env bash
# The test command (what CI runs): formatting, lints, the Rust tests, the
# packaged FMU, the C header check and the fmpy tests. Sets up everything it
# needs on a fresh machine (a Python venv with fmpy from PyPI in .venv).
set -euo pipefail
cd "$(dirname "$0")/../.."

step() { printf '\n== %s\n' "$*"; }

step "toolchain"
cargo --version
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
  rustup component add rustfmt clippy
fi
if ! gcc --version >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq gcc
fi
# plotters (the tool's PNG plots) needs fontconfig and a font; the fmi
# crate (the second importer's test) generates its bindings with bindgen,
# which needs libclang and clang's headers.
PKGS="libfontconfig1-dev fonts-dejavu-core libclang1-14 libclang-common-14-dev"
if ! dpkg -s $PKGS >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq $PKGS
fi

step "rustfmt"
cargo fmt --all -- --check

step "clippy"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test"
cargo test --workspace

step "a second Rust importer: the fmi crate runs the FMU"
cargo test -p fmu --features fmi-import --test fmi_crate

step "valgrind memcheck on the FMU through its C symbols (subset, ~25 s)"
bash fmu/scripts/valgrind.sh

step "package the FMU"
cargo run --release -p fmu -- build

step "C header is current and matches the FMI 2.0 headers"
cargo run --release -p fmu -- header --check

step "Python venv with fmpy"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
CCODE=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
bash fmu/check-header.sh "$CCODE"

step "fmpy tests"
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider
