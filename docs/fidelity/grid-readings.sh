#!/usr/bin/env bash
# The grid readings of docs/FIDELITY.md at full size (50 runs of 500 x 200, roulette):
# ugGEP 1x16 and mgGEP 2x8 in rooms 1 and 3 under each reading the study's text allows.
# Usage: docs/fidelity/grid-readings.sh [OUT]   (default runs/fidelity/grid-readings)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${GEPBOT:-target/release/gepbot}
OUT=${1:-runs/fidelity/grid-readings}
mkdir -p "$OUT"
# name | --set arguments (the defaults of configs/wall-grid-*.toml otherwise)
READINGS=(
  "default|"
  "compass|--set grid.heading=compass"
  "back-keep|--set grid.back=keep"
  "init-root-half|--set evolution.init=root-function-half"
  "init-root|--set evolution.init=root-function"
  "no-action-forward|--set grid.no_action=forward"
  "root-half-forward|--set evolution.init=root-function-half --set grid.no_action=forward"
  "idle-evaluation|--set grid.idle_stops=evaluation"
  "if-obstacle-g1|--set algorithm.linker=IF-OBSTACLE-G1"
)
for r in "${READINGS[@]}"; do
  name=${r%%|*}; sets=${r#*|}
  for alg in ug mg; do
    [[ $name == if-obstacle-g1 && $alg == ug ]] && continue
    for room in room1 room3; do
      f="$OUT/$name-$alg-$room.mcap"
      [[ -s $f ]] && continue
      # shellcheck disable=SC2086
      "$B" evolve --config "configs/wall-grid-$alg.toml" --world "$room" $sets --out "$f" --quiet
    done
  done
done
