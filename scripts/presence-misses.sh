#!/usr/bin/env bash
# What the presence check missed, from the CSV files of
# `sacpid vision-eval --realism --regions FILE`: the tape frames with a region judged, how
# many of them (per condition and sample) no region was taken for tape in, and for each such frame the verdict on its
# longest region on the line (or none on the line). A tape frame with no region judged at
# all has no row in the file.
#
#   scripts/presence-misses.sh regions_1.csv regions_2.csv ...
set -euo pipefail
if [ "$#" -eq 0 ]; then
  echo "usage: $0 REGIONS.csv..." >&2
  exit 2
fi
awk -F, '
FNR == 1 {
  if ($21 != "verdict" || $22 != "on_line") { print FILENAME ": not a --regions file" > "/dev/stderr"; bad = 1; exit 2 }
  f++; next
}
$3 == "tape" {
  k = f ":" $1 ":" $2; seen[k] = 1
  if ($21 == "tape") found[k] = 1
  if ($22 == 1 && $10 + 0 > best[k]) { best[k] = $10 + 0; why[k] = $21 }
}
END {
  if (bad) exit 2
  for (k in seen) if (!(k in found)) { miss++; if (k in why) n[why[k]]++; else n["no region on the line"]++ }
  printf "%d tape frames with a region judged, %d missed; their longest region on the line:\n", length(seen), miss
  for (w in n) printf "  %-22s %d\n", w, n[w]
}' "$@"
