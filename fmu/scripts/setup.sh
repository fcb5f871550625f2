#!/usr/bin/env bash
# Set-up shared by paper.sh and test.sh, sourced by them: the system
# packages the build needs, a Python venv in .venv with what the packaging
# (cargo-zigbuild and zig, for the glibc 2.17 baseline of the packaged
# libraries) and, with SETUP_TESTS=1, the tests need, and the venv's bin on
# the PATH. Expects the Rust toolchain (rustup, cargo).

cargo --version
if ! gcc --version >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq gcc
fi
# plotters (the tool's PNG plots) needs fontconfig and a font; objdump
# checks the packaged libraries' glibc symbol versions; with
# SETUP_LIBCLANG=1 (test.sh --all) the fmi crate's test generates its
# bindings with bindgen, which needs libclang and clang's headers.
PKGS="libfontconfig1-dev fonts-dejavu-core binutils"
if [ "${SETUP_LIBCLANG:-0}" = 1 ]; then
  PKGS="$PKGS libclang1-14 libclang-common-14-dev"
fi
if ! dpkg -s $PKGS >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq $PKGS
fi

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r fmu/requirements-build.txt
if [ "${SETUP_TESTS:-0}" = 1 ]; then
  .venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
fi
export PATH="$PWD/.venv/bin:$PATH"

# Where cargo puts the tool built with `cargo build --profile tool -p fmu`.
FMU_TOOL="${CARGO_TARGET_DIR:-target}/tool/fmu"
export FMU_TOOL
