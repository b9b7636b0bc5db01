#!/usr/bin/env bash
# A whole study under one alternative reading, to count how many of the study's claims hold
# under it by REPORT.md's own verdicts, against the shipped study ($STUDY). The configs that
# take the reading are copied with it set and their run sets run again; every other run set
# is the shipped study's own file (linked), so only the reading's runs are made.
# Usage: docs/fidelity/study-reading.sh NAME SECTION KEY VALUE CONFIGS -- RUN-SET PATTERNS
#   e.g. docs/fidelity/study-reading.sh regulator-truth grid regulator '"truth"' \
#          rg-grid mutation-effect-rg -- 'rg-grid-*' mutation-effect-rg
#   writes runs/fidelity/studies/NAME/REPORT.md; its summary's tally is the count.
set -euo pipefail
cd "$(dirname "$0")/../.."
# shellcheck source=docs/fidelity/lib.sh
source docs/fidelity/lib.sh
NAME=$1 SECTION=$2 KEY=$3 VALUE=$4
shift 4
CONFIGS=()
while [[ $# -gt 0 && $1 != -- ]]; do CONFIGS+=("$1"); shift; done
shift || true
PATTERNS=("$@")
OUT=runs/fidelity/studies/$NAME
mkdir -p "$OUT/configs" "$OUT/study/runs"
cp configs/*.toml "$OUT/configs/"
for c in "${CONFIGS[@]}"; do
  f=$OUT/configs/$c.toml
  grep -q "^$KEY = " "$f" && { echo "$f: $KEY is set already" >&2; exit 2; }
  if grep -q "^\[$SECTION\]" "$f"; then
    sed -i "/^\[$SECTION\]/a $KEY = $VALUE" "$f"
  else
    printf '\n[%s]\n%s = %s\n' "$SECTION" "$KEY" "$VALUE" >>"$f"
  fi
done
for f in "$STUDY"/runs/*.mcap; do
  set_name=$(basename "$f" .mcap)
  rerun=0
  for p in "${PATTERNS[@]}"; do
    # shellcheck disable=SC2053
    [[ $set_name == $p ]] && rerun=1
  done
  t=$OUT/study/runs/$set_name.mcap
  [[ $rerun == 0 && ! -e $t ]] && ln -s "$(realpath "$f")" "$t"
done
"$B" study --out "$OUT/study" --configs "$OUT/configs" --quiet
grep -m1 '^Of [0-9]* claims' "$OUT/study/REPORT.md"
