#!/usr/bin/env python3
"""One line per run file (or per file pair with --compare): runs, successes, success in the
first generation, mean evaluations to success, one-node controllers, gene shares, linker
shares, mutation effect; read from `gepbot report --json`.
Usage: summarise.py [--generations N] FILE... ;  summarise.py --pairs A:B ..."""
import json, os, subprocess, sys

B = os.environ.get("GEPBOT", "target/release/gepbot")


def report(files, compare=None, generations=None):
    cmd = [B, "report", *files, "--json"]
    if compare:
        cmd += ["--compare", *compare]
    if generations:
        cmd += ["--generations", str(generations)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def fmt(v, d=0):
    return "–" if v is None else f"{v:.{d}f}"


def line(e):
    sr = e["curves"]["success_rate"]
    first = next((i for i, s in enumerate(sr) if s > 0), None)
    me = e.get("mutation_effect")
    mut = f"{me['positive']:.3f}/{me['neutral']:.3f}/{me['negative']:.3f} ({me['mean_effect']:.1f})" if me else "–"
    link = ", ".join(f"{k} {v:.2f}" for k, v in e["linker_usage_successful"].items()) or "–"
    genes = ", ".join(f"{v:.2f}" for v in e.get("gene_shares_of_best", [])) or "–"
    return (f"| {e['successful_runs']}/{e['runs']} | {sr[0]:.2f} | {fmt(e['mean_evaluations_to_success'])} "
            f"| {fmt(e['final_best']['mean'], 1)} | {fmt(e['terminal_root_share'], 2)} | {genes} | {link} | {mut} |")


def main(argv):
    gens = None
    if argv[:1] == ["--generations"]:
        gens, argv = int(argv[1]), argv[2:]
    if argv[:1] == ["--pairs"]:
        print("| a | b | z | p (two-sided) |\n|---|---|---|---|")
        for pair in argv[1:]:
            a, b = pair.split(":")
            r = report([a], [b], gens)
            mw = r["comparison"]["mann_whitney"] or {}
            print(f"| {os.path.basename(a)} | {os.path.basename(b)} | {fmt(mw.get('z'), 2)} | {fmt(mw.get('p_two_sided'), 4)} |")
        return
    print("| file | successes | gen-1 success | mean evaluations to success | final best | one-node share | gene shares of best | linkers of successful | mutation +/0/− (mean) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for f in argv:
        e = report([f], None, gens)["experiments"][0]
        print(f"| {os.path.basename(f)} " + line(e))


if __name__ == "__main__":
    main(sys.argv[1:])
