#!/usr/bin/env bash
# The mutation-effect protocol in grid room 2 (10 runs of 500 x 200 each): ugGEP, mgGEP, LE, RG.
# Usage: docs/fidelity/mutation-effect.sh [OUT] [SELECTION]
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${GEPBOT:-target/release/gepbot}
OUT=${1:-runs/fidelity/mutation-effect}; SEL=${2:-roulette}
mkdir -p "$OUT"
case $SEL in
  tournament) set_sel='evolution.selection={ tournament = { fraction = 0.05 } }' ;;
  *) set_sel="evolution.selection=$SEL" ;;
esac
for alg in ug mg le rg; do
  f="$OUT/$SEL-$alg.mcap"
  [[ -s $f ]] && continue
  "$B" evolve --config "configs/mutation-effect-$alg.toml" --set "$set_sel" --out "$f.part" --quiet && mv "$f.part" "$f"
done
