#!/usr/bin/env bash
# The Python package as a user builds it (`pip install ./python`: maturin builds the PyO3
# extension from the workspace) in a virtualenv under target/, then its pytest tests.
# Usage: tests/python/package.sh [GEPBOT]   (default target/release/gepbot, for the CLI side)
set -euo pipefail
cd "$(dirname "$0")/../.."
export GEPBOT=${1:-$PWD/target/release/gepbot}
VENV=target/py-package
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
# the [gym] extra too (gymnasium, pettingzoo, cma), so that gepbot.envs' tests run
"$VENV/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.5,<2" pytest numpy pandas "scikit-learn>=1.6" sympy mypy "gymnasium>=1.0" "pettingzoo>=1.24" "cma>=3"
# the wheel a user's `pip install ./python` builds, kept to install again in a clean venv
rm -rf target/py-wheel
"$VENV/bin/pip" wheel --quiet --disable-pip-version-check --no-deps -w target/py-wheel ./python
"$VENV/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps target/py-wheel/gepbot-*.whl
GEPBOT_PY_TMP=$(mktemp -d)
export GEPBOT_PY_TMP
trap 'rm -rf "$GEPBOT_PY_TMP"' EXIT
"$VENV/bin/python" -m pytest -q python/tests
# the wheel alone in a clean virtualenv outside the tree: its long description, and a
# shipped config run by name
CLEAN=$(mktemp -d)
trap 'rm -rf "$GEPBOT_PY_TMP" "$CLEAN"' EXIT
python3 -m venv "$CLEAN/venv"
"$CLEAN/venv/bin/pip" install --quiet --disable-pip-version-check target/py-wheel/gepbot-*.whl
(cd "$CLEAN" && SOURCE_DATE_EPOCH=1700000000 venv/bin/python -c '
import gepbot, importlib.metadata as m
md = m.metadata("gepbot")
assert "gepbot for Python" in (md.get_payload() or md.get("Description", ""))
run = gepbot.evolve("smoke", generations=2)
assert run.complete and len(run.generations(as_dicts=True)) == 2 * len(run.runs())
print("clean venv: gepbot.evolve(\"smoke\") ran from", run.path)
')
