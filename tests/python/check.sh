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
# kill -9 once the partial file holds so many bytes (of about 570 KB): a moment fixed by the
# run's progress, not by the machine's speed
# (the later cut on one thread: two threads write run 1 in one burst once run 0 is written)
for bytes in 100000 400000; do
  threads=2
  (( bytes > 100000 )) && threads=1
  "$B" evolve --config configs/smoke.toml --quiet --generations 300 --population 400 \
    --threads "$threads" --out "$DIR/cut$bytes.mcap" &
  pid=$!
  part=$DIR/cut$bytes.partial.mcap
  while kill -0 "$pid" 2>/dev/null && (( $(stat -c %s "$part" 2>/dev/null || echo 0) < bytes )); do
    sleep 0.001
  done
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  [[ -s $part ]] || { echo "the run ended before $bytes bytes" >&2; exit 1; }
  "$B" repair "$part"
  partials+=("$part")
done
repaired=("${partials[@]/.partial.mcap/.repaired.mcap}")
"$VENV/bin/python" tests/python/read_run_files.py "$DIR/done.mcap" "${repaired[@]}" \
  --partial "${partials[@]}"
