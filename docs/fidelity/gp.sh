#!/usr/bin/env bash
# The tree-GP baseline at full size: wall-grid-gp in grid rooms 1-5 (50 runs of 1000 x 100) and
# oa-gp in test2 (20 runs of 1000 x 100). Table 4.3 compares it with docs/fidelity/grid.sh's
# ugGEP and mgGEP runs (their first 200 generations: the same 100,000 evaluations).
# Usage: docs/fidelity/gp.sh [OUT]   (default runs/fidelity/gp)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
OUT=${1:-runs/fidelity/gp}
mkdir -p "$OUT"
for room in room1 room2 room3 room4 room5; do
  from_study "$OUT/gp-$room.mcap" "wall-grid-gp-$room" ||
    evolve_once "$OUT/gp-$room.mcap" wall-grid-gp --world "$room"
done
from_study "$OUT/oa-gp.mcap" oa-gp || evolve_once "$OUT/oa-gp.mcap" oa-gp
