#!/usr/bin/env bash
# The grid readings of docs/FIDELITY.md at full size (50 runs of 500 x 200, roulette):
# ugGEP 1x16 and mgGEP 2x8 in rooms 1 and 3 under each reading the study's text allows
# (the room-1 claims for the readings that only concern room 1).
# Usage: docs/fidelity/grid-readings.sh [OUT]   (default runs/fidelity/grid-readings)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/grid-readings}
mkdir -p "$OUT"
# name | algorithms | rooms | --set arguments (the config's own reading otherwise)
READINGS=(
  "default|ug mg|room1 room3|--set evolution.init=uniform --set grid.no_action=stay"
  "compass|ug mg|room1 room3|--set evolution.init=uniform --set grid.no_action=stay --set grid.heading=compass"
  "back-keep|ug mg|room1 room3|--set evolution.init=uniform --set grid.no_action=stay --set grid.back=keep"
  "init-root-half|ug|room1|--set evolution.init=root-function-half --set grid.no_action=stay"
  "init-root|ug|room1|--set evolution.init=root-function --set grid.no_action=stay"
  "no-action-forward|ug|room1|--set evolution.init=uniform --set grid.no_action=forward"
  "root-half-forward|ug mg|room1 room3|--set evolution.init=root-function-half --set grid.no_action=forward"
  "idle-evaluation|ug mg|room1|--set evolution.init=uniform --set grid.no_action=stay --set grid.idle_stops=evaluation"
  "if-obstacle-g1|mg|room1 room3|--set evolution.init=uniform --set grid.no_action=stay --set algorithm.linker=IF-OBSTACLE-G1"
  # the compass robot (Lazarus & Hu's) under the other selections, with the shipped init and
  # no-action readings: the combination issue 27 asks about
  "compass-shipped|ug mg|room1 room3|--set grid.heading=compass"
  "compass-tournament|ug mg|room1 room3|--set grid.heading=compass --set evolution.selection={tournament={fraction=0.05}}"
  "compass-clipped|ug mg|room1 room3|--set grid.heading=compass --set evolution.selection=roulette-clipped"
)
for r in "${READINGS[@]}"; do
  IFS='|' read -r name algs rooms sets <<<"$r"
  for alg in $algs; do
    for room in $rooms; do
      # shellcheck disable=SC2086
      evolve_once "$OUT/$name-$alg-$room.mcap" "wall-grid-$alg" --world "$room" $sets
    done
  done
done
