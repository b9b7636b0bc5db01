#!/usr/bin/env bash
# Chapter 3 with exact coordinates (any new floating-point position earns the point) and the
# other shipped readings (stagnation rule, sensor-velocity turns on the spot), at the
# configs' own sizes: is one coordinate reading enough for chapters 3 and 4.5 together?
# Usage: docs/fidelity/exact.sh [OUT]   (default runs/fidelity/continuous)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${GEPBOT:-target/release/gepbot}
OUT=${1:-runs/fidelity/continuous}
mkdir -p "$OUT"
for c in oa-ug sensor-vel-actions sensor-vel-sensor multi-out-dd adapt-similar adapt-complex \
  multi-out-dd-adapt multi-out-ug-adapt multi-out-sensor-adapt sensor-vel-actions-adapt \
  sensor-vel-sensor-adapt; do
  f="$OUT/exact-$c.mcap"
  [[ -s $f ]] && continue
  "$B" evolve --config "configs/$c.toml" --set task.coordinates=exact --out "$f.part" --quiet \
    && mv "$f.part" "$f"
done
for h in 2 3 5 6 7 8 9 10; do
  f="$OUT/exact-oa-ug-h$h.mcap"
  [[ -s $f ]] && continue
  "$B" evolve --config configs/oa-ug.toml --head "$h" --set task.coordinates=exact --out "$f.part" \
    --quiet && mv "$f.part" "$f"
done
for c in oa-ug multi-out-dd sensor-vel-actions sensor-vel-sensor; do
  f="$OUT/exact-irregular-$c.mcap"
  [[ -s $f ]] && continue
  "$B" evolve --config "configs/$c.toml" --world test2-irregular --set task.coordinates=exact \
    --out "$f.part" --quiet && mv "$f.part" "$f"
done
