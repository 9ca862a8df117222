#!/usr/bin/env bash
# Instruction counts under callgrind (immune to the shared machine's noise): generated against
# hand-written, per family over the benchmarks' 1024-point batch, and for one whole gait.
# Not part of CI. Needs valgrind. Usage: scripts/callgrind.sh [EVAL_PASSES] [GAITS]
set -euo pipefail
cd "$(dirname "$0")/.."
passes=${1:-200}
gaits=${2:-50}
cargo build --release --example profile_gait >/dev/null 2>&1
bin=target/release/examples/profile_gait
out=$(mktemp -d)
ir() { # total instructions of one run
  valgrind --tool=callgrind --callgrind-out-file="$out/cg" "$bin" "$@" >/dev/null 2>"$out/err"
  grep -oP 'Collected : \K[0-9]+' "$out/err"
}
base=$(ir none)
echo "setup only: $base Ir"
printf '%-14s %-12s %14s %14s %8s\n' group family generated hand_written ratio
for fam in tuned-quartic free-sextic circle; do
  g=$(( ($(ir eval generated "$fam" "$passes") - base) ))
  h=$(( ($(ir eval hand "$fam" "$passes") - base) ))
  awk -v f="$fam" -v g="$g" -v h="$h" -v n="$passes" 'BEGIN {
    printf "%-14s %-12s %14.1f %14.1f %8.4f\n", "leg_force", f, g / (n * 1024), h / (n * 1024), g / h }'
done
g=$(( $(ir gait generated "$gaits") - base ))
h=$(( $(ir gait hand "$gaits") - base ))
v=$(( $(ir gait verified "$gaits") - base ))
awk -v g="$g" -v h="$h" -v v="$v" -v n="$gaits" 'BEGIN {
  printf "%-14s %-12s %14.0f %14.0f %8.4f\n", "stance", "tuned-quartic", g / n, h / n, g / h
  printf "(per point for leg_force, per gait for stance; pmb_gait with verification: %.0f Ir/gait)\n", v / n }'
rm -rf "$out"
