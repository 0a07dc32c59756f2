#!/usr/bin/env bash
# Runs a baseline and a current `station` binary alternately on the same campaigns, N times each, in
# one run (this machine is noisy: absolute times are not comparable across runs), prints the median
# wall time of each and the ratio baseline/current, and checks that both write identical CSVs.
#
# Usage: scripts/bench-compare.sh BASE_BIN NEW_BIN [N] [CAMPAIGN.toml ...]
#   default N = 7; default campaigns: the default Experiment 1 campaign at 300 cycles (3,000
#   recorded operations) and campaigns/exp2-rivet-endurance.toml.
# Build a baseline: git worktree add /tmp/base <commit> && (cd /tmp/base &&
#   CARGO_TARGET_DIR=/tmp/base-target cargo build --release --bin station)
set -euo pipefail
base=${1:?baseline binary}; new=${2:?current binary}; n=${3:-7}; shift $(( $# < 3 ? $# : 3 ))
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d /tmp/bench-compare.XXXXXX); trap 'rm -rf "$tmp"' EXIT
camps=("$@")
if [ ${#camps[@]} -eq 0 ]; then
  sed 's/^cycles = 20/cycles = 300/; s/^trace_ops.*/trace_ops = []/' "$root/campaigns/default.toml" > "$tmp/exp1-3000.toml"
  camps=("$tmp/exp1-3000.toml" "$root/campaigns/exp2-rivet-endurance.toml")
fi
wall() { # bin campaign outdir -> seconds
  local s e; s=$(date +%s%N)
  "$1" run "$2" -q --replace --checkpoint-every 0 --out "$3" >/dev/null
  e=$(date +%s%N); echo "scale=4; ($e - $s) / 1000000000" | bc
}
median() { sort -n | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
printf '%-28s %7s %10s %10s %8s %s\n' campaign ops base_s new_s ratio csv
for c in "${camps[@]}"; do
  : > "$tmp/b"; : > "$tmp/n"
  for _ in $(seq "$n"); do
    wall "$base" "$c" "$tmp/ob" >> "$tmp/b"
    wall "$new" "$c" "$tmp/on" >> "$tmp/n"
  done
  same=identical
  for f in operations truth cycles resistance faults; do
    [ -f "$tmp/ob/$f.csv" ] || continue
    cmp -s "$tmp/ob/$f.csv" "$tmp/on/$f.csv" || same="DIFFER($f)"
  done
  ops=$(( $(wc -l < "$tmp/on/operations.csv") - 1 ))
  mb=$(median < "$tmp/b"); mn=$(median < "$tmp/n")
  printf '%-28s %7d %10.4f %10.4f %8.2f %s\n' "$(basename "$c" .toml)" "$ops" "$mb" "$mn" \
    "$(echo "scale=3; $mb / $mn" | bc)" "$same"
done
