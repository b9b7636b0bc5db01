#!/usr/bin/env bash
# Every run behind the tables of docs/FIDELITY.md, then the tables: first a full study (its run
# files are the arms of the shipped readings, so the study's REPORT.md and FIDELITY.md come
# from the same files), then every alternative reading, cheapest first.
# Usage: docs/fidelity/all.sh   (STUDY=runs/study by default; each step skips what it already
#   wrote, so a stopped regeneration continues where it stopped)
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
"$B" study --out "$STUDY"
docs/fidelity/gp.sh
for sel in roulette roulette-clipped tournament; do
  docs/fidelity/mutation-effect.sh runs/fidelity/mutation-effect "$sel"
done
docs/fidelity/continuous.sh runs/fidelity/continuous wall chapter3 forage lerg
docs/fidelity/cells.sh
docs/fidelity/test2-irregular.sh
docs/fidelity/grid.sh runs/fidelity/grid roulette
docs/fidelity/grid-readings.sh
docs/fidelity/continuous.sh runs/fidelity/continuous wall-readings
docs/fidelity/grid.sh runs/fidelity/grid roulette-clipped
docs/fidelity/grid.sh runs/fidelity/grid tournament
docs/fidelity/continuous.sh runs/fidelity/continuous lerg-cells lerg-half
docs/fidelity/tables.py >runs/fidelity/tables.md
echo "tables: runs/fidelity/tables.md"
