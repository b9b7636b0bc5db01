#!/usr/bin/env bash
# The grid part of the study under the shipped readings (docs/FIDELITY.md): ugGEP and mgGEP in
# rooms 1-5, LE and RG in rooms 2-5, the mutation-effect protocol in room 2.
# Usage: docs/fidelity/grid.sh [OUT] [SELECTION] [RUNS] [GENERATIONS] [ROOMS...]
#   SELECTION: roulette (default), roulette-clipped or tournament (5% of the population)
#   GENERATIONS (default 500) for rooms 2-5; room 1 runs 200. The 200-generation arm of the
#   study is the first 200 generations of these runs (gepbot report --generations 200: the
#   engine draws generation by generation, so they are identical to 200-generation runs).
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/grid}; SEL=${2:-roulette}; RUNS=${3:-50}; GENS=${4:-500}
shift $(( $# < 4 ? $# : 4 ))
ROOMS=${*:-room1 room2 room3 room4 room5}
mkdir -p "$OUT"
set_sel=$(selection_set "$SEL")
run() { # config world out
  local gens=$GENS
  [[ $2 == room1 ]] && gens=200
  # the shipped readings at the study's sizes: the study's own run set
  if [[ $SEL == roulette && $RUNS == 50 && $GENS == 500 ]] && from_study "$3" "$1-$2"; then
    return 0
  fi
  local sel=()
  [[ $SEL == roulette ]] || sel=(--set "$set_sel")
  evolve_once "$3" "$1" --world "$2" --runs "$RUNS" --generations "$gens" "${sel[@]}"
}
for room in $ROOMS; do
  for alg in ug mg; do run "wall-grid-$alg" "$room" "$OUT/$SEL-$alg-$room.mcap"; done
  [[ $room == room1 ]] && continue
  run le-grid "$room" "$OUT/$SEL-le-$room.mcap"
  run rg-grid "$room" "$OUT/$SEL-rg-$room.mcap"
done
