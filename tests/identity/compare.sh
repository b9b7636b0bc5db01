#!/usr/bin/env bash
# Byte-for-byte comparison of two gepbot binaries on every shipped config and the outputs made
# from its run files: what a change that is not meant to change a result must keep identical
# (docs/ARCHITECTURE.md, "Invariants"). Not part of CI: it needs a binary of the commit before.
#
# Usage: tests/identity/compare.sh OLD_GEPBOT NEW_GEPBOT
#   e.g. git worktree add /tmp/old HEAD~1 && (cd /tmp/old && cargo build --release -p gep-cli)
#        tests/identity/compare.sh /tmp/old/target/release/gepbot target/release/gepbot
# Prints the differing files (none: "identical") and exits 1 if any differ. Each binary runs
# in the same scratch folder, so paths recorded in outputs are the same.
set -uo pipefail
cd "$(dirname "$0")/../.."
[[ $# -eq 2 && -x $1 && -x $2 ]] || { echo "usage: $0 OLD_GEPBOT NEW_GEPBOT" >&2; exit 2; }
old=$(realpath "$1"); new=$(realpath "$2")
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
export SOURCE_DATE_EPOCH=1700000000

# fixture BIN: every output into $root/work, then moved to $root/<name>
fixture() {
  local B=$1 O=$root/work
  rm -rf "$O"; mkdir -p "$O"
  for c in configs/*.toml; do
    local s; s=$(basename "$c" .toml)
    "$B" evolve --config "$c" --runs 2 --generations 6 --seed 7 --threads 2 -q --out "$O/$s.mcap" >"$O/$s.evolve.txt" 2>&1
    "$B" replay "$O/$s.mcap" --json >"$O/$s.replay.json" 2>&1
    "$B" report "$O/$s.mcap" --markdown >"$O/$s.report.md" 2>&1
    for l in rust c python; do "$B" export "$O/$s.mcap" --lang $l --main --out "$O/$s.export.$l" >/dev/null 2>&1; done
  done
  for s in forage forage-oa wall-cont-mg le-rg-cont-rg multi-out-dd sensor-vel-actions; do
    "$B" evolve --config "configs/$s.toml" --runs 2 --generations 4 --seed 5 --threads 1 -q --set physics=dynamic --out "$O/$s.dyn.mcap" >"$O/$s.dyn.txt" 2>&1
    "$B" replay "$O/$s.dyn.mcap" --dynamic --json >"$O/$s.dyn.replay.json" 2>&1
  done
  "$B" report "$O/forage.mcap" --compare "$O/forage-ug.mcap" --csv "$O/csv" --markdown >"$O/cmp.md" 2>&1
  "$B" report "$O/forage.mcap" --compare "$O/forage-ug.mcap" --json >"$O/cmp.json" 2>&1
  "$B" report "$O/oa-ug.mcap" "$O/multi-out-dd.mcap" --by-head --json >"$O/byhead.json" 2>&1
  "$B" generalize "$O/wall-grid-mg.mcap" --world room5 --json >"$O/gen.json" 2>&1
  "$B" generalize "$O/adapt-similar.mcap" --world test2 >"$O/gen.txt" 2>&1
  "$B" export "$O/forage.mcap" --lang c --out "$O/v.c" --vectors "$O/vectors.txt" >/dev/null 2>&1
  "$B" replay "$O/forage.mcap" --run 1 --svg "$O/best.svg" --mcap "$O/replay.mcap" >/dev/null 2>&1
  "$B" show test1 --svg "$O/test1.svg" >/dev/null 2>&1
  "$B" worlds --json >"$O/worlds.json" 2>&1
  "$B" check configs/*.toml >"$O/check.txt" 2>&1
  "$B" sample --config configs/forage.toml --count 2000 >"$O/sample.txt" 2>&1
  head -c 30000 "$O/forage.mcap" >"$O/cut.partial.mcap"
  "$B" repair "$O/cut.partial.mcap" >"$O/repair.txt" 2>&1
  "$B" study --scale 0.05 --quiet --out "$O/study" >/dev/null 2>&1
  mv "$O" "$root/$2"
}

fixture "$old" old
fixture "$new" new
# a study's runs/NAME.timing.toml holds its machine's clock, never a result
if diff -rq -x '*.timing.toml' "$root/old" "$root/new"; then
  echo "identical ($(find "$root/new" -type f | wc -l) files)"
else
  exit 1
fi
