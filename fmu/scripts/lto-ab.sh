#!/usr/bin/env bash
# Does fat LTO pay? The step benchmark built in the release profile (fat LTO,
# one codegen unit: the FMU's library) and in the tool profile (no LTO, the
# engine in one codegen unit: the tool), run in turn, A B A B ..., on the
# paper's scene at 0.125 mm (linearised, one thread, 1000 steps); prints
# each run's kernel ceiling and whole-step rate and the ratio of medians.
#
#   bash fmu/scripts/lto-ab.sh [ROUNDS]     # default 3
set -euo pipefail
cd "$(dirname "$0")/../.."
rounds=${1:-3}
bench_bin() {
  cargo bench --bench step "$@" --no-run --message-format=json 2>/dev/null \
    | sed -n 's/.*"executable":"\([^"]*step-[^"]*\)".*/\1/p' | tail -n 1
}
A=$(bench_bin)
B=$(bench_bin --profile tool)
args=(--bench --steps 1000 --threads 1 --forms linearised --spacings 0.125e-3 --stream off)
declare -a ra rb
echo "| run | profile | kernels f64 [M/s] | kernels f32 [M/s] | whole step [M updates/s] |"
echo "|---|---|---:|---:|---:|"
for i in $(seq "$rounds"); do
  for which in A B; do
    bin=${!which}
    out=$("$bin" "${args[@]}" 2>&1)
    k=$(echo "$out" | grep '^| 0.125 |' | head -n 1 | awk -F'|' '{print $3 "|" $4}')
    u=$(echo "$out" | grep 'Linearised' | awk -F'|' '{gsub(/ /, "", $15); print $15}')
    name=$([ "$which" = A ] && echo "release (fat LTO)" || echo "tool (no LTO)")
    echo "| $i | $name |$k| $u |"
    if [ "$which" = A ]; then ra+=("$u"); else rb+=("$u"); fi
  done
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR]=$1} END {print (NR % 2) ? v[(NR+1)/2] : (v[NR/2] + v[NR/2+1]) / 2}'; }
ma=$(median "${ra[@]}"); mb=$(median "${rb[@]}")
echo
echo "median whole step: release $ma, tool $mb M updates/s; release / tool = $(awk -v a="$ma" -v b="$mb" 'BEGIN {printf "%.3f", a / b}')"
