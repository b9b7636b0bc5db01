#!/usr/bin/env bash
# gep-core's tree GP against DEAP's gp module on Koza's quartic (the same set-up, see
# crates/gep-core/examples/gp_quartic.rs and benches/peer/deap_quartic.py), whole run against
# whole run on one core, SEEDS seeds each: success rates, best-of-run errors side by side with a
# Mann-Whitney test, and the speed ratio. Installs DEAP into a virtualenv under target/ itself.
# Usage: benches/peer/gp_compare.sh [SEEDS]   (default 30)
set -euo pipefail
cd "$(dirname "$0")/../.."
N=${1:-30}
VENV=target/py-deap
[[ -x $VENV/bin/python ]] || python3 -m venv "$VENV"
"$VENV/bin/pip" install --quiet --disable-pip-version-check deap
cargo build --release --quiet -p gep-core --example gp_quartic
SEEDS=$(seq 1 "$N")
# shellcheck disable=SC2086
RAYON_NUM_THREADS=1 target/release/examples/gp_quartic $SEEDS > target/gp-quartic-gep-core.txt
# shellcheck disable=SC2086
"$VENV/bin/python" benches/peer/deap_quartic.py $SEEDS > target/gp-quartic-deap.txt
python3 - target/gp-quartic-gep-core.txt target/gp-quartic-deap.txt <<'PY'
import math, statistics, sys

def read(path):
    rows = [l.split() for l in open(path) if l.strip()]
    return [float(r[1]) for r in rows], [float(r[2]) for r in rows], [r[4] == "true" for r in rows]

def mann_whitney(a, b):
    """Two-tailed Mann-Whitney U (normal approximation, ties corrected): z, p."""
    both = sorted((v, k) for k, s in enumerate((a, b)) for v in s)
    ranks, i = {0: 0.0, 1: 0.0}, 0
    ties = 0.0
    while i < len(both):
        j = i
        while j < len(both) and both[j][0] == both[i][0]:
            j += 1
        r = (i + j + 1) / 2
        t = j - i
        ties += t**3 - t
        for k in range(i, j):
            ranks[both[k][1]] += r
        i = j
    n1, n2 = len(a), len(b)
    u = ranks[0] - n1 * (n1 + 1) / 2
    n = n1 + n2
    var = n1 * n2 / 12 * ((n + 1) - ties / (n * (n - 1)))
    if var <= 0:
        return None, None
    z = (u - n1 * n2 / 2) / math.sqrt(var)
    return z, math.erfc(abs(z) / math.sqrt(2))

def quartiles(v):
    q = statistics.quantiles(v, n=4, method="inclusive")
    return f"{q[1]:.4f} [{q[0]:.4f}–{q[2]:.4f}]"

ts_r, e_r, s_r = read(sys.argv[1])
ts_p, e_p, s_p = read(sys.argv[2])
print(f"Koza's quartic, {len(e_r)} seeds each, population 500 x 50 generations, one core")
print("                    success  best-of-run error: median [Q1-Q3]   mean run time")
print(f"gep-core tree GP    {sum(s_r):>2}/{len(s_r)}    {quartiles(e_r):<36} {statistics.mean(ts_r):.3f} s")
print(f"DEAP gp             {sum(s_p):>2}/{len(s_p)}    {quartiles(e_p):<36} {statistics.mean(ts_p):.3f} s")
z, p = mann_whitney(e_r, e_p)
print("Mann-Whitney U on best-of-run errors: " + ("all tied" if z is None else f"z = {z:.2f}, p = {p:.3f} (two-tailed)"))
print(f"speed: gep-core {statistics.mean(ts_p) / statistics.mean(ts_r):.1f}x DEAP (mean run time)")
PY
