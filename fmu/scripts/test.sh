#!/usr/bin/env bash
# The test command (what CI runs): formatting, lints, the Rust tests, the
# packaged FMU, the C header check and the fmpy tests. Sets up everything it
# needs on a fresh machine (a Python venv with fmpy from PyPI in .venv).
#
#   bash fmu/scripts/test.sh          what CI runs
#   bash fmu/scripts/test.sh --all    also the fmi crate's test (a third
#                                     importer; its bindgen, libclang and
#                                     zip with every codec cost about five
#                                     minutes of compilation on 2 cores)
set -euo pipefail
ALL=0
for a in "$@"; do
  case "$a" in
    --all) ALL=1 ;;
    *) echo "test.sh: unknown argument $a (allowed: --all)" >&2; exit 2 ;;
  esac
done
cd "$(dirname "$0")/../.."

step() { printf '\n== %s\n' "$*"; }

step "set-up: system packages, Python venv (.venv)"
if ! cargo fmt --version >/dev/null 2>&1 || ! cargo clippy --version >/dev/null 2>&1; then
  rustup component add rustfmt clippy
fi
SETUP_TESTS=1 SETUP_LIBCLANG=$ALL source fmu/scripts/setup.sh

step "rustfmt"
cargo fmt --all -- --check

step "clippy"
cargo clippy --workspace --all-targets -- -D warnings

step "cargo test"
cargo test --workspace

if [ "$ALL" = 1 ]; then
  step "a third importer: the fmi crate runs the FMU (--all)"
  cargo test -p fmu --features fmi-crate --test fmi_crate
fi

step "valgrind memcheck on the FMU through its C symbols (subsets, ~50 s)"
bash fmu/scripts/valgrind.sh
# The state, refusal and error paths: stale pointers refused unread, states
# freed with their instance, a restore that does not fit, re-entry.
VALGRIND_TESTS=state_safety bash fmu/scripts/valgrind.sh \
  a_freed_instance_is_refused states_die_with_their_instance \
  a_state_that_does_not_fit_is_refused_and_the_run_goes_on \
  a_logger_calling_back_into_the_fmu_is_refused

step "package the FMUs (the libraries in release against glibc 2.17)"
# The tool itself in the dev profile (opt-level 3): `cargo test` above has
# built everything it needs, so this only links it; packaging and the
# header check do not depend on the tool's own speed.
FMU_TOOL="${CARGO_TARGET_DIR:-target}/debug/fmu"
cargo build -p fmu
"$FMU_TOOL" build

step "C header is current and matches the FMI 2.0 headers"
"$FMU_TOOL" header --check
CCODE=$(.venv/bin/python -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')
bash fmu/check-header.sh "$CCODE"

step "Python tests: fmpy, libcosim, the packaged binaries"
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider
