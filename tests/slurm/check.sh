#!/usr/bin/env bash
# The study's Slurm path for real: a one-node Slurm cluster on this machine (Debian's slurm-wlm
# and munge, tests/slurm/local-cluster.sh), `gepbot study --scale 0.02 --slurm`, sbatch, and the
# report compared byte for byte with a local study's at the same scale.
# Usage: tests/slurm/check.sh [GEPBOT]   (default target/release/gepbot; needs root and apt-get,
# skipped with a message where they are missing)
set -euo pipefail
cd "$(dirname "$0")/../.."
B=$(realpath "${1:-target/release/gepbot}")
SCALE=(--scale 0.02)
skip() { echo "tests/slurm/check.sh: skipped: $*" >&2; exit 0; }
[[ $(id -u) == 0 ]] || skip "a local Slurm cluster needs root"
command -v slurmctld >/dev/null || command -v apt-get >/dev/null ||
  skip "apt-get is not available to install slurm-wlm and munge"
if ! bash tests/slurm/local-cluster.sh start >/tmp/gepbot-slurm-start.log 2>&1; then
  command -v slurmctld >/dev/null ||
    skip "slurm-wlm could not be installed ($(tail -1 /tmp/gepbot-slurm-start.log))"
  cat /tmp/gepbot-slurm-start.log >&2
  echo "tests/slurm/check.sh: Slurm is installed but did not start" >&2
  exit 1
fi
DIR=$(mktemp -d)
trap 'bash tests/slurm/local-cluster.sh stop >/dev/null 2>&1 || true; rm -rf "$DIR"' EXIT
"$B" study "$DIR/local" "${SCALE[@]}" --quiet
"$B" study "$DIR/cluster" "${SCALE[@]}" --slurm
job=$(sbatch --parsable "$DIR/cluster/study.sbatch")
echo "submitted job array $job"
for _ in $(seq 900); do
  [[ -z $(squeue -h 2>/dev/null) && -s $DIR/cluster/REPORT.md ]] && break
  sleep 1
done
[[ -z $(squeue -h) ]] || { squeue >&2; echo "the array did not finish in 15 min" >&2; exit 1; }
if [[ ! -s $DIR/cluster/REPORT.md ]]; then
  tail -n 20 "$DIR"/cluster/slurm/*.log >&2 || true
  echo "the report job wrote no REPORT.md" >&2
  exit 1
fi
for part in REPORT.md plots csv; do
  diff -r "$DIR/local/$part" "$DIR/cluster/$part" >/dev/null ||
    { echo "$part differs between the local and the Slurm study" >&2; exit 1; }
done
shards=$(find "$DIR/cluster/runs" -name '*.shard-*-of-*.mcap' | wc -l)
echo "Slurm study ($shards shard files) and local study give the same REPORT.md, plots and csv"
