#!/usr/bin/env bash
# Re-record the regression recordings in this folder (run from the repository root after
# `cargo build --release`). Do this on purpose only, when a change to vision, control, the
# simulator or a shipped model is meant to change behaviour; commit the new files with the
# change and say why in the commit message. tests/cli_record.rs replays every file here with
# the controller it names and fails on any difference beyond `sacpid replay`'s tolerance.
#
# Each file is a 30 s segment (sim.timeout) of one seeded, jittered episode from the start
# of a shipped path, long enough to pass its first fork or crossing, <= 1 MB.
set -euo pipefail
B=${SACPID:-target/release/sacpid}
D=tests/data/recordings
rec() { # rec <path> <file stem> <controller args...>
  local path=$1 stem=$2; shift 2
  "$B" eval --path "$path" --episodes 1 --seed 1 --set sim.timeout=30 \
    --out "$(mktemp -d)" --record "$D/$stem.mcap" "$@" >/dev/null
}
for p in path1 path2 path3 path4 test; do
  rec "$p" "${p}-pid" --controller pid
  rec "$p" "${p}-fuzzy" --controller fuzzy
done
for k in 1 2 3 4; do rec "path$k" "path$k-model$k" --model "model$k"; done
rec test test-general --model general
ls -l "$D"/*.mcap
