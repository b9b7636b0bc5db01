#!/usr/bin/env python3
"""The tables of docs/FIDELITY.md, computed from the run files the scripts beside this file
write. Usage: docs/fidelity/tables.py [ROOT]   (default runs/fidelity; subfolders grid/,
mutation-effect/, grid-readings/, continuous/). Every number comes from `gepbot report --json`;
missing files are skipped."""
import json, os, subprocess, sys
from functools import lru_cache

B = os.environ.get("GEPBOT", "target/release/gepbot")
ROOT = sys.argv[1] if len(sys.argv) > 1 else "runs/fidelity"


@lru_cache(maxsize=None)
def report(files, compare=(), generations=None):
    cmd = [B, "report", *files, "--json"]
    if compare:
        cmd += ["--compare", *compare]
    if generations:
        cmd += ["--generations", str(generations)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def exp(f, gens=None):
    return report((f,), (), gens)["experiments"][0]


def mw(a, b, gens=None):
    m = report((a,), (b,), gens)["comparison"]["mann_whitney"]
    return (m["z"], m["p_two_sided"]) if m else (None, None)


def have(*files):
    return all(os.path.exists(f) for f in files)


def f0(v, d=0):
    return "–" if v is None else f"{v:.{d}f}"


def first_successes(e):
    """Generation of each successful run's first success, from the success-rate curve."""
    sr, n, out, prev = e["curves"]["success_rate"], e["runs"], [], 0
    for g, s in enumerate(sr):
        k = round(s * n)
        out += [g] * (k - prev)
        prev = k
    return out


def gen_summary(e):
    g = first_successes(e)
    if not g:
        return "–"
    g.sort()
    return f"{g[len(g) // 2]} [{g[0]}–{g[-1]}]"


def orf_mean(e):
    h = e["orf_lengths"]
    n = sum(h.values())
    return sum(int(k) * v for k, v in h.items()) / n if n else None


def linkers(e):
    return ", ".join(f"{k} {v:.2f}" for k, v in e["linker_usage_successful"].items()) or "–"


def genes(e):
    return ", ".join(f"{v:.2f}" for v in e.get("gene_shares_of_best", [])) or "–"


def grid_table(sel):
    d = f"{ROOT}/grid"
    rows = []
    for room in ["room1", "room2", "room3", "room4", "room5"]:
        for arm in ([200] if room == "room1" else [200, 500]):
            # rooms 2-5 ran 500 generations; their 200-generation arm is the first 200
            gens = 200 if room != "room1" and arm == 200 else None
            ug = f"{d}/{sel}-ug-{room}.mcap"
            for alg in ["ug", "mg", "le", "rg"]:
                f = f"{d}/{sel}-{alg}-{room}.mcap"
                if not have(f):
                    continue
                e = exp(f, gens)
                z, p = mw(f, ug, gens) if alg != "ug" and have(ug) else (None, None)
                size = orf_mean(e) if gens is None else None
                rows.append(f"| {room} | {arm} | {alg} | {e['successful_runs']}/{e['runs']} | "
                            f"{round(e['curves']['success_rate'][0] * e['runs'])} | "
                            f"{f0(e['mean_evaluations_to_success'])} | {gen_summary(e)} | {f0(z, 2)} | "
                            f"{f0(p, 4)} | {linkers(e) if alg == 'le' else '–'} | {genes(e)} | {f0(size, 1)} |")
    if not rows:
        return ""
    head = ("| room | generations | algorithm | successes | solved in gen 1 | mean evaluations to success | "
            "first success: median [range] | z vs ugGEP | p | linkers of successful LE | gene shares of best | "
            "mean ORF length (final) |\n|---|---|---|---|---|---|---|---|---|---|---|---|")
    return head + "\n" + "\n".join(rows)


def pairs_table(pairs, gens=None):
    rows = []
    for label, a, b in pairs:
        if have(a, b):
            z, p = mw(a, b, gens)
            rows.append(f"| {label} | {f0(z, 2)} | {f0(p, 4)} |")
    return ("| comparison (a vs b) | z | p (two-sided) |\n|---|---|---|\n" + "\n".join(rows)) if rows else ""


def gp_table():
    """Table 4.3: tree GP (1000 x 100) against ugGEP and mgGEP (500 x 200) per room."""
    d, g = f"{ROOT}/gp", f"{ROOT}/grid"
    rows = []
    for room in ["room1", "room2", "room3", "room4", "room5"]:
        gp = f"{d}/gp-{room}.mcap"
        if not have(gp):
            continue
        cells = []
        e = exp(gp)
        cells.append(f"{e['successful_runs']}/{e['runs']} · {f0(e['mean_evaluations_to_success'])}")
        zs = []
        for alg in ["ug", "mg"]:
            f = f"{g}/roulette-{alg}-{room}.mcap"
            if not have(f):
                cells.append("–")
                zs.append("–")
                continue
            gens = None if room == "room1" else 200
            x = exp(f, gens)
            cells.append(f"{x['successful_runs']}/{x['runs']} · {f0(x['mean_evaluations_to_success'])}")
            z, p = mw(gp, f, gens)
            zs.append(f"{f0(z, 2)} (p {f0(p, 4)})")
        rows.append(f"| {room} | " + " | ".join(cells) + " | " + " | ".join(zs) + " |")
    if not rows:
        return ""
    head = ("| room | GP: successes · mean evaluations to success | ugGEP | mgGEP | z GP vs ugGEP | z GP vs mgGEP |\n"
            "|---|---|---|---|---|---|")
    oa = f"{d}/oa-gp.mcap"
    tail = ""
    if have(oa):
        e = exp(oa)
        tail = (f"\n\noa-gp (test2, 20 runs of 1000 x 100): {e['successful_runs']}/{e['runs']} successes, "
                f"mean evaluations to success {f0(e['mean_evaluations_to_success'])}, first success {gen_summary(e)}.")
    return head + "\n" + "\n".join(rows) + tail


def mutation_table():
    d = f"{ROOT}/mutation-effect"
    rows = []
    for sel in ["roulette", "roulette-clipped", "tournament"]:
        for alg in ["ug", "mg", "le", "rg"]:
            f = f"{d}/{sel}-{alg}.mcap"
            if have(f):
                e = exp(f)
                m = e["mutation_effect"]
                rows.append(f"| {sel} | {alg} | {m['positive']:.3f} | {m['neutral']:.3f} | {m['negative']:.3f} | "
                            f"{m['mean_effect']:.1f} | {m['mutants']} | {e['successful_runs']}/{e['runs']} |")
    return ("| selection | algorithm | positive | neutral | negative | mean effect | mutants | successes |\n"
            "|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)) if rows else ""


def simple_table(files):
    rows = []
    for label, f in files:
        if not have(f):
            continue
        e = exp(f)
        gen = e["generalization"]
        tests = ", ".join(f"{w} {g['test_mean']:.0f}" for w, g in gen.items()) or "–"
        rows.append(f"| {label} | {e['successful_runs']}/{e['runs']} | {gen_summary(e)} | "
                    f"{f0(e['final_best']['mean'], 1)} | {f0(e['final_best']['median'], 0)} | {tests} | {linkers(e)} |")
    return ("| experiment | successes | first success: median [range] | final best mean | median | "
            "best controllers' test fitness (mean) | linkers of successful LE |\n"
            "|---|---|---|---|---|---|---|\n" + "\n".join(rows)) if rows else ""


def cross_room(files):
    """Share of runs whose best controller reaches each test room's predicate."""
    maxima = {"wall2": 640, "wall3": 680, "wall4": 720, "wall5": 760,
              "room1": 600, "room2": 640, "room3": 680, "room4": 720, "room5": 760}
    rows = []
    for label, f in files:
        if not have(f):
            continue
        e = exp(f)
        cells = []
        for w, g in e["generalization"].items():
            ok = sum(1 for t in g["test"] if t >= maxima.get(w, 1e9))
            cells.append(f"{w} {ok}/{len(g['test'])}")
        rows.append(f"| {label} | {', '.join(cells) or '–'} |")
    return ("| trained | best controllers reaching the test room's predicate |\n|---|---|\n" + "\n".join(rows)) if rows else ""


@lru_cache(maxsize=None)
def generalize(f, world):
    cmd = [B, "generalize", f, "--world", world, "--json"]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def generalisation_table(files):
    """Every controller of the final populations in the test world (gepbot generalize)."""
    rows = []
    for label, f, world in files:
        if not have(f):
            continue
        g = generalize(f, world)
        fp, su = g["final_population"], g["successful_unique"]
        rows.append(f"| {label} | {world} | {fp['train_mean']:.0f} | {fp['test_mean']:.0f} | {fp['share_at_threshold']:.3f} | "
                    f"{f0(fp['correlation'], 2)} | {su['count']} | {f0(su['test_mean'] if su['count'] else None)} |")
    return ("| trained | test world | final populations: train mean | test mean | share ≥ threshold | train-test r | "
            "unique successful controllers | their test mean |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)) if rows else ""


def readings():
    d = f"{ROOT}/grid-readings"
    names = ["default", "compass", "back-keep", "init-root", "init-root-half", "no-action-forward",
             "root-half-forward", "idle-evaluation", "if-obstacle-g1", "compass-shipped",
             "compass-tournament", "compass-clipped"]
    rows = []
    for n in names:
        for room in ["room1", "room3"]:
            ug, mg = f"{d}/{n}-ug-{room}.mcap", f"{d}/{n}-mg-{room}.mcap"
            for alg, f in [("ug", ug), ("mg", mg)]:
                if not have(f):
                    continue
                e = exp(f)
                z, p = mw(mg, ug) if alg == "mg" and have(ug) else (None, None)
                rows.append(f"| {n} | {room} | {alg} | {e['successful_runs']}/{e['runs']} | "
                            f"{round(e['curves']['success_rate'][0] * e['runs'])} | "
                            f"{f0(e['mean_evaluations_to_success'])} | {f0(z, 2)} | {f0(p, 4)} | {genes(e)} |")
    return ("| reading | room | algorithm | successes | solved in gen 1 | mean evaluations to success | "
            "z mg vs ug | p | gene shares of best |\n|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)) if rows else ""


def provenance():
    """The commit and the binary the tables came from, for FIDELITY.md to state."""
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    version = subprocess.run([B, "--version"], capture_output=True, text=True).stdout.strip()
    study = os.environ.get("STUDY", "runs/study")
    return (f"Generated by `docs/fidelity/all.sh` (`docs/fidelity/tables.py {ROOT}`) at commit {commit or '?'} "
            f"with {version or B}; the shipped readings' arms are the run files of the full study in `{study}`.")


def main():
    c = f"{ROOT}/continuous"
    out = [provenance()]
    out.append("## Grid readings (50 runs of 500 x 200, roulette)\n\n" + readings())
    for sel in ["roulette", "roulette-clipped", "tournament"]:
        t = grid_table(sel)
        if t:
            rg = [(f"rg {r}", f"{ROOT}/grid/{sel}-rg-{r}.mcap") for r in ["room2", "room3", "room4"]]
            out.append(f"## Grid, selection {sel} (50 runs)\n\n" + t + "\n\nCross-room (mgGEP-RG, 500 generations):\n\n" + cross_room(rg))
    out.append("## Mutation effect (grid room 2, 10 runs of 500 x 200)\n\n" + mutation_table())
    walls = [(f"{alg} {room}", f"{c}/wall-{alg}-{room}.mcap") for room in ["wall2", "wall3", "wall4", "wall5"] for alg in ["ug", "mg"]]
    walls += [(f"{alg} wall2, cells reading", f"{c}/wall-cells-{alg}-wall2.mcap") for alg in ["ug", "mg"]]
    walls += [(f"{alg} {room}, {tag}", f"{c}/wall-{pre}-{alg}-{room}.mcap") for tag, pre in
              [("within 0.5 m", "half"), ("from the edge", "edge")]
              for room in ["wall2", "wall3", "wall4", "wall5"] for alg in ["ug", "mg"]]
    out.append("## Continuous wall following (20 runs of 500 x 200)\n\n" + simple_table(walls) + "\n\n" +
               pairs_table([(f"mg vs ug {r}", f"{c}/wall-mg-{r}.mcap", f"{c}/wall-ug-{r}.mcap") for r in ["wall2", "wall3", "wall4", "wall5"]] +
                           [("mg vs ug wall2, cells reading", f"{c}/wall-cells-mg-wall2.mcap", f"{c}/wall-cells-ug-wall2.mcap")]) +
               "\n\n" + cross_room([(l, f) for l, f in walls if "wall2" in l]))
    names = ["adapt-similar", "adapt-complex", "sensor-vel-actions", "sensor-vel-sensor", "multi-out-dd",
             "sensor-vel-actions-adapt", "sensor-vel-sensor-adapt", "multi-out-dd-adapt", "multi-out-ug-adapt",
             "multi-out-sensor-adapt"]
    ch3 = [(f"oa-ug h={h}", f"{c}/oa-ug-h{h}.mcap") for h in range(2, 11)]
    ch3 += [(n, f"{c}/{n}.mcap") for n in names]
    ch3 += [(f"oa-ug h={h}, cells", f"{c}/cells-oa-ug-h{h}.mcap") for h in range(2, 11)]
    ch3 += [(f"{n}, cells", f"{c}/cells-{n}.mcap") for n in names]
    ch3 += [(f"{n}, earlier readings (cells, no stagnation rule, turns keep v)", f"{c}/old-{n}.mcap")
            for n in ["multi-out-dd", "sensor-vel-actions", "sensor-vel-sensor"]]
    ch3 += [(f"{n}, wheel base 0.3 m", f"{c}/wheel-base-0.3-{n}.mcap") for n in ["multi-out-dd", "multi-out-dd-adapt"]]
    irregular = ["oa-ug", "multi-out-dd", "sensor-vel-actions", "sensor-vel-sensor"]
    ch3 += [(f"{n} in test2-irregular", f"{c}/irregular-{n}.mcap") for n in irregular]
    ch3 += [(f"{n} in test2-irregular, cells", f"{c}/cells-irregular-{n}.mcap") for n in irregular]
    ch3 += [(f"oa-ug h={h} in test2-irregular, cells", f"{c}/cells-irregular-oa-ug-h{h}.mcap") for h in [2, 3, 5, 6, 7, 8, 9, 10]]
    ch3 += [(f"{n} → test2-irregular, cells", f"{c}/cells-irregular-{n}.mcap")
            for n in ["adapt-similar", "sensor-vel-actions-adapt", "sensor-vel-sensor-adapt"]]
    pairs = []
    for tag, pre in [("", ""), ("cells: ", "cells-"), ("earlier readings: ", "old-"),
                     ("test2-irregular: ", "irregular-"), ("test2-irregular, cells: ", "cells-irregular-")]:
        pairs += [
            (f"{tag}multi-out-dd vs ugGEP (sensor-vel-actions)", f"{c}/{pre}multi-out-dd.mcap", f"{c}/{pre}sensor-vel-actions.mcap"),
            (f"{tag}multi-out-dd vs ugGEP-sensor (sensor-vel-sensor)", f"{c}/{pre}multi-out-dd.mcap", f"{c}/{pre}sensor-vel-sensor.mcap"),
            (f"{tag}sensor-vel-sensor vs sensor-vel-actions", f"{c}/{pre}sensor-vel-sensor.mcap", f"{c}/{pre}sensor-vel-actions.mcap"),
        ]
    pairs.append(("wheel base 0.3 m: multi-out-dd vs ugGEP", f"{c}/wheel-base-0.3-multi-out-dd.mcap", f"{c}/sensor-vel-actions.mcap"))
    pairs.append(("wheel base 0.3 m: multi-out-dd vs ugGEP-sensor", f"{c}/wheel-base-0.3-multi-out-dd.mcap", f"{c}/sensor-vel-sensor.mcap"))
    for tag, pre in [("", ""), ("cells: ", "cells-")]:
        pairs += [
            (f"{tag}train1: multi-out-dd-adapt vs multi-out-ug-adapt", f"{c}/{pre}multi-out-dd-adapt.mcap", f"{c}/{pre}multi-out-ug-adapt.mcap"),
            (f"{tag}train1: multi-out-dd-adapt vs multi-out-sensor-adapt", f"{c}/{pre}multi-out-dd-adapt.mcap", f"{c}/{pre}multi-out-sensor-adapt.mcap"),
        ]
    out.append("## Chapter 3 (20 runs each, the configs' sizes)\n\n" + simple_table(ch3) + "\n\n" + pairs_table(pairs))
    gen = []
    for tag, pre in [("", ""), (", cells", "cells-")]:
        gen += [(n + tag, f"{c}/{pre}{n}.mcap", w) for n, w in [
            ("adapt-similar", "test2"), ("adapt-complex", "test1"), ("multi-out-dd-adapt", "test1"),
            ("multi-out-ug-adapt", "test1"), ("multi-out-sensor-adapt", "test1"),
            ("sensor-vel-actions-adapt", "test2"), ("sensor-vel-sensor-adapt", "test2")]]
    out.append("### Generalisation (gepbot generalize: the whole final populations)\n\n" + generalisation_table(gen))
    coords = ["oa", "cascaded", "energy", "ug"]
    fr = [(f"forage-{k}", f"{c}/forage-{k}.mcap") for k in coords] + [(f"forage-{k}, cells", f"{c}/forage-cells-{k}.mcap") for k in coords]
    fp = []
    for tag, pre in [("exact", "forage-"), ("cells", "forage-cells-")]:
        for i, a in enumerate(coords):
            for b in coords[i + 1:]:
                fp.append((f"{a} vs {b} ({tag})", f"{c}/{pre}{a}.mcap", f"{c}/{pre}{b}.mcap"))
    out.append("## Foraging (20 runs of 100 x 200)\n\n" + simple_table(fr) + "\n\n" + pairs_table(fp))
    lr = [(f"{alg} {room}", f"{c}/lerg-{alg}-{room}.mcap") for room in ["wall2", "wall3", "wall4", "wall5"] for alg in ["mg", "le", "rg", "mgl"]]
    lr.append(("le-ifand wall2", f"{c}/lerg-le-ifand-wall2.mcap"))
    lr += [(f"{alg} wall2, within 0.5 m", f"{c}/lerg-half-{alg}-wall2.mcap") for alg in ["mg", "le", "rg", "mgl", "le-ifand"]]
    lr += [(f"{alg} wall2, cell points (earlier reading)", f"{c}/lerg-cells-{alg}-wall2.mcap") for alg in ["mg", "le", "rg", "mgl"]]
    lp = [(f"{alg} vs mg {room}", f"{c}/lerg-{alg}-{room}.mcap", f"{c}/lerg-mg-{room}.mcap") for room in ["wall2", "wall3", "wall4", "wall5"] for alg in ["le", "rg", "mgl"]]
    lp += [(f"rg vs mgl {room}", f"{c}/lerg-rg-{room}.mcap", f"{c}/lerg-mgl-{room}.mcap") for room in ["wall2", "wall3", "wall4", "wall5"]]
    lp += [(f"{alg} vs mg wall2, within 0.5 m", f"{c}/lerg-half-{alg}-wall2.mcap", f"{c}/lerg-half-mg-wall2.mcap") for alg in ["le", "rg", "mgl", "le-ifand"]]
    lp += [("rg vs mgl wall2, within 0.5 m", f"{c}/lerg-half-rg-wall2.mcap", f"{c}/lerg-half-mgl-wall2.mcap")]
    lp += [(f"{alg} vs mg wall2, cell points", f"{c}/lerg-cells-{alg}-wall2.mcap", f"{c}/lerg-cells-mg-wall2.mcap") for alg in ["le", "rg", "mgl"]]
    lp += [("rg vs mgl wall2, cell points", f"{c}/lerg-cells-rg-wall2.mcap", f"{c}/lerg-cells-mgl-wall2.mcap")]
    gp = gp_table()
    if gp:
        out.append("## Tree GP against ugGEP and mgGEP (Table 4.3; GEP's first 200 generations, roulette)\n\n"
                   "`docs/fidelity/gp.sh` (50 runs of 1000 x 100 per room, Koza's defaults) against the roulette runs\n"
                   "of `docs/fidelity/grid.sh`; z on each run's average best fitness.\n\n" + gp)
    out.append("## Continuous LE / RG (20 runs of 500 x 500)\n\n" + simple_table(lr) + "\n\n" + pairs_table(lp) +
               "\n\nThe 200-generation arm:\n\n" + pairs_table(lp, 200))
    print("\n\n".join(x for x in out if x.strip()))


if __name__ == "__main__":
    main()
