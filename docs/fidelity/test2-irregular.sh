#!/usr/bin/env bash
# Chapter 3 in the other reading of test2 (test2-irregular: twice the density, irregular
# places) at the configs' own sizes, under the shipped readings and with cells coordinates:
# oa-ug, sensor-vel and multi-out; with cells also the oa-ug head sweep and the
# generalisation tests from train2 into it.
# Usage: docs/fidelity/test2-irregular.sh [OUT]   (default runs/fidelity/continuous)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/continuous}
mkdir -p "$OUT"
run() { # name config [evolve flags...]
  local name=$1
  shift
  evolve_once "$OUT/$name.mcap" "$@"
}
cells="--set task.coordinates=cells"
for c in oa-ug multi-out-dd sensor-vel-actions sensor-vel-sensor; do
  run "irregular-$c" "$c" --world test2-irregular
  # shellcheck disable=SC2086
  run "cells-irregular-$c" "$c" --world test2-irregular $cells
done
for h in 2 3 5 6 7 8 9 10; do
  # shellcheck disable=SC2086
  run "cells-irregular-oa-ug-h$h" oa-ug --world test2-irregular --head "$h" $cells
done
for c in adapt-similar sensor-vel-actions-adapt sensor-vel-sensor-adapt; do
  # shellcheck disable=SC2086
  run "cells-irregular-$c" "$c" --set 'world.test=["test2-irregular"]' $cells
done
