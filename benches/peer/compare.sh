#!/usr/bin/env bash
# The peer comparison users quote: Ferreira's sextic, whole run against whole run on one core,
# gep-core (examples/symbolic_regression.rs --time) against geppy (Python GEP on DEAP,
# benches/peer/geppy_sextic.py) with the same settings and seeds. Installs geppy into a
# virtualenv under target/ itself. Both score the same 20 fitness cases with the same fitness
# (gep-core's example writes them to target/sextic-cases.txt for geppy to read).
# Usage: benches/peer/compare.sh [SEED...]  (default 1 2 3)
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=("${@:-1 2 3}")
read -ra SEEDS <<< "${SEEDS[*]}"
VENV=target/py-geppy
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check geppy deap
cargo build --release --quiet -p gep-core --example symbolic_regression
target/release/examples/symbolic_regression --cases > target/sextic-cases.txt
RUST=$(RAYON_NUM_THREADS=1 target/release/examples/symbolic_regression --time "${SEEDS[@]}")
PY=$("$VENV/bin/python" benches/peer/geppy_sextic.py target/sextic-cases.txt "${SEEDS[@]}" 2>/dev/null |
  grep -E '^[0-9]+ [0-9.]+ ')
echo "seed  gep-core (s)  geppy (s)  ratio   best gep-core / geppy"
join <(echo "$RUST" | sort) <(echo "$PY" | sort) |
  awk '{ printf "%4s  %12.4f  %9.3f  %6.0fx  %s / %s\n", $1, $2, $4, $4 / $2, $3, $5; r += $4 / $2; n++
         a += ($3 >= 2000); b += ($5 >= 2000) }
       END { printf "mean ratio %.0fx over %d seeds; solved (2000) gep-core %d, geppy %d\n", r / n, n, a, b }'
