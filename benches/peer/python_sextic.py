"""Ferreira's sextic through the Python package (gepbot.Regressor), set up exactly as
geppy_sextic.py: the same 20 cases (the file `symbolic_regression --cases` writes), F = {+, -,
*, protected /}, T = {x}, 3 genes of head 7 linked by +, population 100, 100 generations
without the early stop, roulette with one elite, the same operator rates and the same
fitness (per case max(0, 100 - 1000 |error|), a hit within 1e-4 scoring 100).
Usage: python_sextic.py CASES SEED...   (run with RAYON_NUM_THREADS=1 for one core)
Prints one line per seed: seed, seconds for the whole run, best fitness."""
import sys
import time

import numpy as np

import gepbot

sys.path.insert(0, __file__.rsplit("/", 1)[0])
import geppy_sextic  # noqa: E402  (the same cases file reader; geppy itself is imported there)


def read_cases(path):
    """geppy_sextic.py's cases, as numpy arrays."""
    xs, ys, m, precision, penalty = geppy_sextic.read_cases(path)
    return np.array(xs).reshape(-1, 1), np.array(ys), m, precision, penalty


if __name__ == "__main__":
    x, y, m, precision, penalty = read_cases(sys.argv[1])
    for seed in [int(s) for s in sys.argv[2:]] or [1, 2, 3]:
        r = gepbot.Regressor(
            functions="+ - * /", head=7, genes=3, linker="+", population=100, generations=100,
            mutation=0.044, random_state=seed, criterion="hits", m=m, precision=precision, penalty=penalty,
            stop=False,
        )
        start = time.perf_counter()
        r.fit(x, y)
        print(f"{seed} {time.perf_counter() - start:.4f} {r.fitness:.2f}")
