#!/usr/bin/env bash
# The peer comparisons from Python (issue: gepbot for Python): Ferreira's sextic through the
# package (gepbot.Regressor) against geppy on the same cases and settings, and a symbolic
# regression of 3000 rows against gplearn's SymbolicRegressor at equal population and
# generations; both on one core (RAYON_NUM_THREADS=1). Installs geppy, deap, gplearn and the
# package (pip install ./python) into a virtualenv under target/ itself.
# Usage: benches/peer/python_compare.sh [SEED...]  (default 1 2 3)
set -euo pipefail
cd "$(dirname "$0")/../.."
SEEDS=("${@:-1 2 3}")
read -ra SEEDS <<< "${SEEDS[*]}"
VENV=target/py-peer
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.5,<2" geppy deap gplearn numpy "scikit-learn>=1.6"
"$VENV/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
cargo build --release --quiet -p gep-core --example symbolic_regression
target/release/examples/symbolic_regression --cases > target/sextic-cases.txt
export RAYON_NUM_THREADS=1
PKG=$("$VENV/bin/python" benches/peer/python_sextic.py target/sextic-cases.txt "${SEEDS[@]}" 2>/dev/null |
  grep -E '^[0-9]+ [0-9.]+ ')
GEPPY=$("$VENV/bin/python" benches/peer/geppy_sextic.py target/sextic-cases.txt "${SEEDS[@]}" 2>/dev/null |
  grep -E '^[0-9]+ [0-9.]+ ')
echo "sextic: seed  gepbot (s)  geppy (s)  ratio   best gepbot / geppy (2000 = solved)"
join <(echo "$PKG" | sort) <(echo "$GEPPY" | sort) |
  awk '{ printf "%4s  %10.4f  %9.3f  %6.0fx  %s / %s\n", $1, $2, $4, $4 / $2, $3, $5; r += $4 / $2; n++ }
       END { printf "mean ratio %.0fx over %d seeds\n", r / n, n }'
echo "gplearn: seed  gepbot (s)  gplearn (s)  ratio  RMSE gepbot / gplearn"
"$VENV/bin/python" benches/peer/python_gplearn.py "${SEEDS[@]}" |
  awk '{ printf "%4s  %10.3f  %11.3f  %5.1fx  %s / %s\n", $1, $2, $3, $4, $5, $6 }'
