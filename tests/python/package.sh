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
"$VENV/bin/pip" install --quiet --disable-pip-version-check "maturin>=1.5,<2" pytest numpy pandas "gymnasium>=1.0" "pettingzoo>=1.24" "cma>=3"
"$VENV/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
GEPBOT_PY_TMP=$(mktemp -d)
export GEPBOT_PY_TMP
trap 'rm -rf "$GEPBOT_PY_TMP"' EXIT
"$VENV/bin/python" -m pytest -q python/tests
