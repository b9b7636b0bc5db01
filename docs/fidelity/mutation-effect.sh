#!/usr/bin/env bash
# The mutation-effect protocol in grid room 2 (10 runs of 500 x 200 each): ugGEP, mgGEP, LE, RG.
# Usage: docs/fidelity/mutation-effect.sh [OUT] [SELECTION]
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/mutation-effect}; SEL=${2:-roulette}
mkdir -p "$OUT"
set_sel=$(selection_set "$SEL")
for alg in ug mg le rg; do
  f=$OUT/$SEL-$alg.mcap
  [[ $SEL == roulette ]] && from_study "$f" "mutation-effect-$alg" && continue
  evolve_once "$f" "mutation-effect-$alg" --set "$set_sel"
done
