#!/usr/bin/env bash
# Chapter 3 in the other reading of test2 (test2-irregular: twice the density, irregular
# places) at the configs' own sizes: the oa-ug head sweep, sensor-vel, multi-out, and the
# generalisation tests from train2 into it.
# Usage: docs/fidelity/test2-irregular.sh [OUT]   (default runs/fidelity/continuous)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${GEPBOT:-target/release/gepbot}
OUT=${1:-runs/fidelity/continuous}
mkdir -p "$OUT"
run() { # name config [evolve flags...]
  local f=$OUT/irregular-$1.mcap config=configs/$2.toml
  shift 2
  [[ -s $f ]] && return 0
  "$B" evolve --config "$config" --out "$f.part" --quiet "$@" && mv "$f.part" "$f"
}
for c in oa-ug multi-out-dd sensor-vel-actions sensor-vel-sensor; do
  run "$c" "$c" --world test2-irregular
done
for h in 2 3 5 6 7 8 9 10; do run "oa-ug-h$h" oa-ug --world test2-irregular --head "$h"; done
for c in adapt-similar sensor-vel-actions-adapt sensor-vel-sensor-adapt; do
  run "$c" "$c" --set 'world.test=["test2-irregular"]'
done
