#!/usr/bin/env bash
# The cost of the live view: the same campaign run unserved and served (`--serve`, with a client
# following its event stream as a browser does), alternately, N times each, in one run (this
# machine is noisy: only times taken side by side compare). Prints the median wall time of each
# (summary.json's wall_time_s, the campaign's own time, and the process's) and the ratio
# served/unserved, and checks that both write identical result files (summary.json, with its
# wall-clock fields, aside).
#
# Usage: scripts/live-bench.sh [N] [CAMPAIGN.toml]
#   default N = 7; default campaign: the default Experiment 1 campaign at 3,000 cycles (30,000
#   recorded operations, a few seconds). STATION: the binary [target/release/station].
set -euo pipefail
n=${1:-7}
root=$(cd "$(dirname "$0")/.." && pwd)
station=${STATION:-$root/target/release/station}
tmp=$(mktemp -d /tmp/live-bench.XXXXXX); trap 'rm -rf "$tmp"' EXIT
camp=${2:-}
if [ -z "$camp" ]; then
  camp="$tmp/exp1-3000.toml"
  sed 's/^cycles = 20/cycles = 3000/' "$root/campaigns/default.toml" > "$camp"
fi
now() { date +%s%N; }
unserved() { # outdir -> "campaign_s process_s"
  local s e; s=$(now)
  "$station" run "$camp" -q --replace --checkpoint-every 0 --out "$1" >/dev/null
  e=$(now); echo "$(jq_wall "$1") $(( (e - s) / 1000000 ))"
}
served() { # outdir -> "campaign_s process_s"
  local s e url pid
  s=$(now)
  "$station" run "$camp" -q --replace --checkpoint-every 0 --out "$1" --serve 2> "$tmp/err" >/dev/null &
  pid=$!
  for _ in $(seq 200); do grep -q '^live view: ' "$tmp/err" && break; sleep 0.01; done
  url=$(sed -n 's/^live view: //p' "$tmp/err")
  curl -sN "${url/\/?token=/\/events?token=}" > /dev/null &
  local client=$!
  wait "$pid"
  e=$(now)
  kill "$client" 2>/dev/null || true; wait "$client" 2>/dev/null || true
  echo "$(jq_wall "$1") $(( (e - s) / 1000000 ))"
}
jq_wall() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]+"/summary.json"))["wall_time_s"])' "$1"; }
: > "$tmp/u"; : > "$tmp/s"
for i in $(seq "$n"); do
  unserved "$tmp/ou" >> "$tmp/u"
  served "$tmp/os" >> "$tmp/s"
done
python3 - "$tmp/u" "$tmp/s" <<'PY'
import statistics, sys
u = [tuple(map(float, l.split())) for l in open(sys.argv[1])]
s = [tuple(map(float, l.split())) for l in open(sys.argv[2])]
mu, ms = statistics.median(x[0] for x in u), statistics.median(x[0] for x in s)
pu, ps = statistics.median(x[1] for x in u) / 1e3, statistics.median(x[1] for x in s) / 1e3
print(f"runs of each: {len(u)}")
print(f"campaign wall time (summary.json), median: unserved {mu:.3f} s, served {ms:.3f} s, ratio {ms/mu:.3f}")
print(f"process wall time, median:                 unserved {pu:.3f} s, served {ps:.3f} s, ratio {ps/pu:.3f}")
PY
for p in "$tmp"/ou/*; do
  f=$(basename "$p")
  [ "$f" = summary.json ] && continue  # its wall-clock fields differ
  cmp -s "$p" "$tmp/os/$f" || { echo "$f differs between the served and the unserved run"; exit 1; }
done
echo "the result files of both are identical (summary.json aside)"
