"""gepbot.Regressor against gplearn and pyoperon at equal budgets (population x generations)
on standard symbolic-regression problems (Nguyen, Keijzer, Feynman), one thread each:
median wall time per fit, median test R², and how many runs solved the problem (test R² of
at least 0.999999). Prints a Markdown table (BENCHMARKS.md, "Symbolic regression against
peers").

Usage (a virtualenv with the package installed, and the peers):
    pip install ./python gplearn pyoperon
    python benches/peer/sr_peers.py [--population 200] [--generations 50] [--seeds 3]
"""

import argparse
import statistics
import time
import warnings

import numpy as np

PROBLEMS = {
    # name: (function of the columns, variables, training range)
    "Nguyen-5": (lambda x: np.sin(x[:, 0] ** 2) * np.cos(x[:, 0]) - 1, 1, (-1, 1)),
    "Nguyen-7": (lambda x: np.log(x[:, 0] + 1) + np.log(x[:, 0] ** 2 + 1), 1, (0, 2)),
    "Keijzer-11": (lambda x: x[:, 0] * x[:, 1] + np.sin((x[:, 0] - 1) * (x[:, 1] - 1)), 2, (-3, 3)),
    "Feynman I.6.2a": (lambda x: np.exp(-x[:, 0] ** 2 / 2) / np.sqrt(2 * np.pi), 1, (1, 3)),
    "Feynman I.14.4": (lambda x: 0.5 * x[:, 0] * x[:, 1] ** 2, 2, (1, 5)),
}

SOLVED = 0.999999


def r2(y, p):
    p = np.nan_to_num(np.asarray(p, dtype=float), nan=0.0, posinf=0.0, neginf=0.0)
    return 1 - float(((y - p) ** 2).sum() / ((y - y.mean()) ** 2).sum())


def peers(population, generations):
    """Each tool's estimator for a seed, at population x generations."""
    import gepbot

    tools = {}
    gep = dict(functions="+ - * / sin cos exp log", head=7, genes=3, constants=5,
               population=population, generations=generations, n_jobs=1)
    tools["gepbot"] = lambda s: gepbot.Regressor(random_state=s, **gep)
    tools["gepbot optimize=10"] = lambda s: gepbot.Regressor(random_state=s, optimize=10, **gep)
    try:
        from gplearn.genetic import SymbolicRegressor as GpLearn

        tools["gplearn"] = lambda s: GpLearn(
            population_size=population, generations=generations, random_state=s, n_jobs=1,
            function_set=("add", "sub", "mul", "div", "sin", "cos", "log"), stopping_criteria=1e-9,
        )
    except ImportError:
        pass
    try:
        from pyoperon.sklearn import SymbolicRegressor as Operon

        tools["pyoperon"] = lambda s: Operon(
            population_size=population, generations=generations,
            max_evaluations=population * generations, n_threads=1, random_state=s,
            allowed_symbols="add,sub,mul,div,constant,variable,sin,cos,exp,log",
            optimizer_iterations=10,
        )
    except ImportError:
        pass
    return tools


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--population", type=int, default=200)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--rows", type=int, default=100)
    a = ap.parse_args()
    tools = peers(a.population, a.generations)
    rows = []
    for name, (f, d, (lo, hi)) in PROBLEMS.items():
        rng = np.random.default_rng(42)
        xtr = rng.uniform(lo, hi, size=(a.rows, d))
        xte = rng.uniform(lo, hi, size=(a.rows, d))
        ytr, yte = f(xtr), f(xte)
        for tool, make in tools.items():
            times, scores = [], []
            for s in range(1, a.seeds + 1):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t = time.perf_counter()
                    model = make(s).fit(xtr, ytr)
                    times.append(time.perf_counter() - t)
                    scores.append(r2(yte, model.predict(xte)))
            rows.append((name, tool, statistics.median(times), statistics.median(scores),
                         sum(sc >= SOLVED for sc in scores), a.seeds))
            print(f"{name:16} {tool:20} {rows[-1][2]:8.3f} s  R² {rows[-1][3]:.6f}  "
                  f"solved {rows[-1][4]}/{a.seeds}", flush=True)
    print()
    print(f"| problem | tool | median time per fit (s) | median test R² | solved (R² ≥ {SOLVED}) |")
    print("| --- | --- | ---: | ---: | ---: |")
    for name, tool, t, sc, solved, n in rows:
        print(f"| {name} | {tool} | {t:.3f} | {sc:.6f} | {solved}/{n} |")


if __name__ == "__main__":
    main()
