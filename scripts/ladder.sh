#!/usr/bin/env bash
# The latency and speed ladder: each controller on the given paths with the command delay at
# 0, 1, 2, 3 control periods (robot.command_delay, 0.1 s each) and the cruise speed b_x at
# 0.35, 0.5, 0.65 m/s (control.b_x), N jittered episodes per path and rung, seeds 1..N.
# Models run in their own training config with the rung's key on top (eval --model), the
# fixed PID in its tuned config; every other setting stays as shipped. Prints one markdown
# table per rung (successes per path and controller) and writes $OUT (default ladder.json).
# Every controller runs on the nominal camera (models/robot's own config randomises it);
# SET="--set k=v ..." adds overrides for every controller.
# Usage: bash scripts/ladder.sh [PATHS] [EPISODES] [CONTROLLERS]   (after cargo build --release;
#   B=path/to/sacpid runs another binary, e.g. a copy kept while the tree is rebuilt)
#   CONTROLLERS: space-separated model names, or pid:CONFIG for a fixed PID.
set -euo pipefail
cd "$(dirname "$0")/.."
B=${B:-target/release/sacpid}
PATHS=${1:-suite/heldout}
N=${2:-50}
CTRLS=${3:-"robot general pid:configs/tuned/suite-train-v4.toml"}
RUNGS=${RUNGS:-"robot.command_delay=0 robot.command_delay=1 robot.command_delay=2 robot.command_delay=3 control.b_x=0.35 control.b_x=0.5 control.b_x=0.65"}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')" >&2
for rung in $RUNGS; do
  for c in $CTRLS; do
    case $c in
      pid:*) args=(--controller pid --config "${c#pid:}") ;;
      *) args=(--model "$c") ;;
    esac
    out="$tmp/$(echo "$rung-$c" | tr '/:=' '___').json"
    $B eval "${args[@]}" --path "$PATHS" --episodes "$N" --seed 1 --set "$rung" \
      --set camera.randomize.enabled=false --set camera.randomize.realism=0 ${SET:-} \
      --out "${out%.json}.run" --json >"$out" 2>/dev/null
    echo "$rung $c done" >&2
  done
done
python3 - "$tmp" "$RUNGS" "$CTRLS" "$N" <<'PY'
import json, sys, glob, os
tmp, rungs, ctrls, n = sys.argv[1], sys.argv[2].split(), sys.argv[3].split(), int(sys.argv[4])
def load(rung, c):
    name = (rung + "-" + c).replace("/", "_").replace(":", "_").replace("=", "_")
    return json.load(open(os.path.join(tmp, name + ".json")))["rows"]
table = {}
for rung in rungs:
    for c in ctrls:
        for r in load(rung, c):
            table.setdefault(rung, {}).setdefault(r["path"], {})[c] = r["successes"]
json.dump({"episodes": n, "table": table}, open(os.environ.get("OUT", "ladder.json"), "w"), indent=1)
label = lambda c: c.split("/")[-1].replace(".toml", "") if c.startswith("pid:") else c
for rung in rungs:
    print(f"\n{rung} (successes of {n})\n")
    print("| path | " + " | ".join(label(c) for c in ctrls) + " |")
    print("| --- |" + " --- |" * len(ctrls))
    for path, row in table[rung].items():
        best = max(row.values())
        cells = [(f"**{row[c]}**" if row[c] == best else str(row[c])) for c in ctrls]
        print(f"| {path} | " + " | ".join(cells) + " |")
PY
