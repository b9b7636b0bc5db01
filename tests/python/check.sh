#!/usr/bin/env bash
# Run files of killed, stopped and finished runs open with the official Python MCAP reader:
# kill -9 at several moments, `gepbot repair`, then make_reader / NonSeekingReader.
# Usage: tests/python/check.sh [GEPBOT]   (default target/release/gepbot; a venv under target/)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=${1:-target/release/gepbot}
VENV=target/py-mcap
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check mcap
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
"$B" evolve --config configs/smoke.toml --quiet --out "$DIR/done.mcap"
partials=()
for ms in 400 1500; do
  "$B" evolve --config configs/smoke.toml --quiet --generations 300 --population 400 \
    --out "$DIR/cut$ms.mcap" &
  pid=$!
  sleep "$(awk "BEGIN { print $ms / 1000 }")"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [[ -s $DIR/cut$ms.partial.mcap ]]; then
    "$B" repair "$DIR/cut$ms.partial.mcap"
    partials+=("$DIR/cut$ms.partial.mcap")
  fi
done
(( ${#partials[@]} > 0 )) || { echo "no kill landed inside a run" >&2; exit 1; }
repaired=("${partials[@]/.partial.mcap/.repaired.mcap}")
"$VENV/bin/python" tests/python/read_run_files.py "$DIR/done.mcap" "${repaired[@]}" \
  --partial "${partials[@]}"
