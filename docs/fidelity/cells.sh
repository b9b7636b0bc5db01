#!/usr/bin/env bash
# Chapter 3 with the earlier coordinate reading (cells of half a step at the top speed) and
# the other shipped readings (stagnation rule, sensor-velocity turns on the spot), at the
# configs' own sizes, to compare with the shipped exact coordinates.
# Usage: docs/fidelity/cells.sh [OUT]   (default runs/fidelity/continuous)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/continuous}
mkdir -p "$OUT"
run() { # name config [evolve flags...]
  local name=$1
  shift
  evolve_once "$OUT/cells-$name.mcap" "$@" --set task.coordinates=cells
}
for h in 2 3 4 5 6 7 8 9 10; do run "oa-ug-h$h" oa-ug --head "$h"; done
for c in "${CHAPTER3[@]}"; do
  run "$c" "$c"
done
