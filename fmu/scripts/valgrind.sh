#!/usr/bin/env bash
# Runs a subset of the libloading FMU tests (tests/fmu_api/, built in the
# dev profile) under valgrind's memcheck: the cdylib is driven through its C
# symbols, so invalid reads and writes, uses of uninitialised memory and
# leaks in the FMI layer show up. Exits non-zero on any error or
# definite/possible leak.
#
#   bash fmu/scripts/valgrind.sh                 # the default subset
#   bash fmu/scripts/valgrind.sh TEST_NAME ...   # other tests of fmu_api, by
#                                                # their full names (module::test,
#                                                # as `cargo test --test fmu_api
#                                                # -- --list` prints them)
#   VALGRIND_TESTS=fmu_fuzz bash fmu/scripts/valgrind.sh random_call_sequences_are_survived
set -euo pipefail
cd "$(dirname "$0")/../.."

if ! command -v valgrind >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq valgrind
fi

target=${VALGRIND_TESTS:-fmu_api}
tests=("$@")
if [ ${#tests[@]} -eq 0 ]; then
  tests=(lifecycle::normal_life_cycle states::serialized_state_in_a_new_instance)
fi

# Build the test binary and the cdylib it loads (libmpscrack.so next to it).
bin=$(cargo test --test "$target" --no-run --message-format=json 2>/dev/null \
  | sed -n "s/.*\"executable\":\"\([^\"]*$target[^\"]*\)\".*/\1/p" | tail -n 1)
if [ -z "$bin" ] || [ ! -x "$bin" ]; then
  echo "valgrind.sh: could not find the $target test binary" >&2
  exit 2
fi
echo "== valgrind memcheck: $bin -- ${tests[*]}"

# Three kinds of block are reported "possibly lost" that are no leak of the
# FMU: the thread handle the test harness keeps for its main thread, the
# crossbeam-epoch record of a rayon worker of a freed instance's pool (the
# pool's threads end asynchronously after the pool is dropped and may still
# be exiting when the process does), and the table of the layer's registry
# of live instance and state addresses (a static that lives as long as the
# library; hashbrown points into the middle of its allocation). All are
# suppressed by their stacks.
supp=$(mktemp)
trap 'rm -f "$supp"' EXIT
cat >"$supp" <<'SUPP'
{
   test-harness-current-thread-handle
   Memcheck:Leak
   match-leak-kinds: possible
   ...
   fun:*init_current*
}
{
   live-address-registry
   Memcheck:Leak
   match-leak-kinds: possible
   ...
   fun:*fmi_export*ptr*register_*
}
{
   rayon-worker-epoch-record-at-exit
   Memcheck:Leak
   match-leak-kinds: possible
   ...
   fun:*crossbeam_epoch*Collector*register*
}
SUPP

# One test thread: valgrind serialises threads anyway, and the report reads
# better. --exact: only the named tests.
valgrind \
  --suppressions="$supp" \
  --error-exitcode=1 \
  --leak-check=full \
  --errors-for-leak-kinds=definite,possible \
  --show-leak-kinds=definite,possible \
  --track-origins=yes \
  --quiet \
  "$bin" --exact --test-threads 1 "${tests[@]}"
echo "== valgrind: clean"
