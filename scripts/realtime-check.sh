#!/usr/bin/env bash
# sim-robot --realtime (10 Hz, the wall clock) and drive over UDP (commands, odometry) and TCP
# (frames) on loopback: the shipped general on path4 and hairpin_s, seeds 1-5 (the defaults of
# drive: 1 s ramp, 300 ms watchdog, lost-line stop after 5 frames). Prints one line per lap:
# status, steps, mean |x4|, and drive's frame-to-command latency. About 80 s per lap.
# Usage: bash scripts/realtime-check.sh [PATHS] [SEEDS]   (after cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."
B=target/release/sacpid
PATHS=${1:-"path4 hairpin_s"}
SEEDS=${2:-"1 2 3 4 5"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
port=5700
for p in $PATHS; do
  for s in $SEEDS; do
    port=$((port + 2))
    $B sim-robot --path "$p" --seed "$s" --realtime --listen "udp:127.0.0.1:$port" \
      --frames "tcp:127.0.0.1:$((port + 1))" --config models/general/config.toml \
      --result "$tmp/r.json" 2>/dev/null &
    sim=$!
    $B drive --model general --camera "tcp:127.0.0.1:$((port + 1))" \
      --robot "udp:127.0.0.1:$port" --json >"$tmp/d.json" 2>/dev/null
    wait $sim
    python3 - "$p" "$s" "$tmp/r.json" "$tmp/d.json" <<'PY'
import json, sys
p, s, r, d = sys.argv[1], sys.argv[2], json.load(open(sys.argv[3])), json.load(open(sys.argv[4]))
l = d["latency_ms"]
print(f"{p:10} seed {s}: {r['status']:8} {r['steps']:4} steps, |x4| {r['x4_abs_mean']:.4f}, "
      f"{d['commands']} commands, latency p50 {l['p50']:.3f} ms p99 {l['p99']:.3f} ms max {l['max']:.3f} ms")
PY
  done
done
