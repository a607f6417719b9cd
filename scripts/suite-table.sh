#!/usr/bin/env bash
# The path-suite table with intervals: each controller on the given paths, N jittered
# episodes per path, seed 1; prints one markdown table (rows: paths, columns: controllers;
# cells: successes with their Wilson 95 % interval, mean velocity m/s, mean |x4|), the totals
# per path group, and writes $OUT (default suite-table.json). A cell is bold only where its
# interval lies above the next-best controller's on that path (the sweep report's rule).
# Usage: bash scripts/suite-table.sh [PATHS] [EPISODES] [CONTROLLERS]  (after cargo build --release)
#   CONTROLLERS: space-separated NAME=ARGS, ARGS the eval arguments with ',' for spaces, e.g.
#   "general=--model,general v3=--controller,pid,--config,configs/tuned/suite-train-v3.toml"
set -euo pipefail
cd "$(dirname "$0")/.."
B=target/release/sacpid
PATHS=${1:-suite,paper}
N=${2:-50}
CTRLS=${3:-"general=--model,general v3=--controller,pid,--config,configs/tuned/suite-train-v3.toml"}
JOBS=${JOBS:-2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //'), $JOBS at a time" >&2
run() {
  local name=${1%%=*} spec=${1#*=}
  IFS=',' read -r -a args <<<"$spec"
  local t0; t0=$(date +%s)
  $B eval "${args[@]}" --path "$PATHS" --episodes "$N" --seed 1 \
    --out "$tmp/$name.run" --json >"$tmp/$name.json" 2>"$tmp/$name.log" \
    || { echo "$name failed:" >&2; tail -5 "$tmp/$name.log" >&2; return 1; }
  echo "$name done in $(( $(date +%s) - t0 )) s" >&2
}
pids=()
for c in $CTRLS; do
  run "$c" & pids+=($!)
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do sleep 1; done
done
for p in "${pids[@]}"; do wait "$p"; done
names=$(for c in $CTRLS; do printf '%s ' "${c%%=*}"; done)
groups=$($B paths 2>/dev/null | awk 'NR>1 {print $1 "=" $2}' | tr '\n' ' ' || true)
python3 - "$tmp" "$names" "$N" "$groups" <<'PY'
import json, os, sys
tmp, names, n, groups = sys.argv[1], sys.argv[2].split(), int(sys.argv[3]), sys.argv[4].split()
group = dict(g.split("=", 1) for g in groups if "=" in g)
rows = {c: {r["path"]: r for r in json.load(open(os.path.join(tmp, c + ".json")))["rows"]} for c in names}
paths = list(rows[names[0]].keys())
json.dump({"episodes": n, "rows": rows}, open(os.environ.get("OUT", "suite-table.json"), "w"), indent=1)
pct = lambda x: f"{100 * x:.0f}"
print("| path | group | " + " | ".join(names) + " |")
print("| --- | --- |" + " --- |" * len(names))
for p in paths:
    cells = {c: rows[c][p] for c in names}
    order = sorted(names, key=lambda c: -cells[c]["success_rate"])
    best, nxt = order[0], (order[1] if len(order) > 1 else None)
    sep = nxt is not None and cells[best]["success_ci_low"] > cells[nxt]["success_ci_high"]
    out = []
    for c in names:
        r = cells[c]
        s = f'{r["successes"]} [{pct(r["success_ci_low"])}, {pct(r["success_ci_high"])}]'
        if sep and c == best:
            s = f"**{s}**"
        out.append(f'{s}, {r["velocity_mean"]:.3f}, {r["x4_abs_mean"]:.4f}')
    print(f"| {p} | {group.get(p, '')} | " + " | ".join(out) + " |")
print()
for g in dict.fromkeys(group.get(p, "") for p in paths):
    ps = [p for p in paths if group.get(p, "") == g]
    tot = ", ".join(f'{c} {sum(rows[c][p]["successes"] for p in ps)}' for c in names)
    print(f"- {g or 'other'} ({len(ps)} paths, of {len(ps) * n}): {tot}")
PY
