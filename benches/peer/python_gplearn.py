"""Symbolic regression of a few thousand rows: gepbot.Regressor against gplearn's
SymbolicRegressor at equal population and generations on one core, the same functions and
rows. y = x0^2 - x1 * x2 + sin(x0) on 3000 rows drawn uniformly from [-2, 2]^3 (seeded).
Usage: python_gplearn.py [SEED...]   (run with RAYON_NUM_THREADS=1 for one core)
Prints one line per seed: seed, gepbot seconds, gplearn seconds, ratio, gepbot RMSE, gplearn RMSE."""
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import gepbot  # noqa: E402
from gplearn.genetic import SymbolicRegressor  # noqa: E402

POPULATION, GENERATIONS, ROWS = 500, 30, 3000


def data(seed):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-2, 2, size=(ROWS, 3))
    return x, x[:, 0] ** 2 - x[:, 1] * x[:, 2] + np.sin(x[:, 0])


def rmse(pred, y):
    return float(np.sqrt(np.mean((pred - y) ** 2)))


if __name__ == "__main__":
    for seed in [int(s) for s in sys.argv[1:]] or [1, 2, 3]:
        x, y = data(seed)
        g = gepbot.Regressor(functions="+ - * / sin", head=8, genes=3, linker="+",
                             population=POPULATION, generations=GENERATIONS, random_state=seed, stop=False)
        t = time.perf_counter()
        g.fit(x, y)
        tg = time.perf_counter() - t
        s = SymbolicRegressor(population_size=POPULATION, generations=GENERATIONS,
                              function_set=("add", "sub", "mul", "div", "sin"), n_jobs=1,
                              random_state=seed, verbose=0)
        t = time.perf_counter()
        s.fit(x, y)
        ts = time.perf_counter() - t
        print(f"{seed} {tg:.3f} {ts:.3f} {ts / tg:.1f} {rmse(g.predict(x), y):.4f} {rmse(s.predict(x), y):.4f}")
