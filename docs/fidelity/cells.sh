#!/usr/bin/env bash
# Chapter 3 with the earlier coordinate reading (cells of half a step at the top speed) and
# the other shipped readings (stagnation rule, sensor-velocity turns on the spot), at the
# configs' own sizes, to compare with the shipped exact coordinates.
# Usage: docs/fidelity/cells.sh [OUT]   (default runs/fidelity/continuous)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${GEPBOT:-target/release/gepbot}
OUT=${1:-runs/fidelity/continuous}
mkdir -p "$OUT"
run() { # name config [evolve flags...]
  local f=$OUT/cells-$1.mcap config=configs/$2.toml
  shift 2
  [[ -s $f ]] && return 0
  "$B" evolve --config "$config" --set task.coordinates=cells --out "$f.part" --quiet "$@" \
    && mv "$f.part" "$f"
}
for h in 2 3 4 5 6 7 8 9 10; do run "oa-ug-h$h" oa-ug --head "$h"; done
for c in adapt-similar adapt-complex sensor-vel-actions sensor-vel-sensor multi-out-dd \
  sensor-vel-actions-adapt sensor-vel-sensor-adapt multi-out-dd-adapt multi-out-ug-adapt \
  multi-out-sensor-adapt; do
  run "$c" "$c"
done
