"""Reference runs for the optimiser cross-check of tests/neural.rs (docs/NEURAL.md): pycma's
CMA-ES and evorobotpy2's OpenAI-ES update (bin/openaies.py, written out in numpy) on the
sphere, Rosenbrock and Rastrigin functions; prints, per case, the median evaluations to the
target over the seeds (the budget + 1 where a run does not reach it).

Usage: python3 crosscheck.py  (needs numpy and cma)
"""

import math
import sys

import numpy as np

import cma

SEEDS = range(1, 4)


def sphere(x):
    return float(np.sum(x * x))


def rosenbrock(x):
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1.0 - x[:-1]) ** 2))


def rastrigin(x):
    return float(10.0 * len(x) + np.sum(x * x - 10.0 * np.cos(2.0 * math.pi * x)))


FUNCTIONS = {"sphere": sphere, "rosenbrock": rosenbrock, "rastrigin": rastrigin}

# name, function, dimension, x0, sigma0, lambda, target, budget: the cases of tests/neural.rs
CMA_CASES = [
    ("sphere", 10, 1.0, 0.5, 10, 1e-8, 20000),
    ("sphere", 50, 1.0, 0.5, 16, 1e-8, 60000),
    ("rosenbrock", 10, 0.0, 0.5, 10, 1e-8, 40000),
    ("rastrigin", 10, 2.0, 2.0, 200, 1e-8, 100000),
]

# name, dimension, x0, sigma (noiseStdDev), step size, samples (batchSize), target, budget
ES_CASES = [
    ("sphere", 10, 1.0, 0.02, 0.01, 20, 1e-2, 40000),
    ("sphere", 50, 1.0, 0.02, 0.01, 20, 5e-2, 80000),
    ("rosenbrock", 10, 0.0, 0.02, 0.01, 20, 1.0, 200000),
    ("rastrigin", 10, 0.3, 0.02, 0.01, 20, 0.5, 40000),
]


def cma_evals(name, n, x0, sigma0, lam, target, budget, seed):
    f = FUNCTIONS[name]
    es = cma.CMAEvolutionStrategy(
        [x0] * n,
        sigma0,
        {"popsize": lam, "seed": seed, "verbose": -9, "CMA_active": False,
         "tolfun": 0, "tolfunhist": 0, "tolx": 0, "tolstagnation": 10**9,
         "tolflatfitness": 10**9, "maxfevals": budget},
    )
    evals = 0
    while evals < budget:
        xs = es.ask()
        fs = [f(np.asarray(x)) for x in xs]
        evals += len(xs)
        if min(fs) < target:
            return evals
        es.tell(xs, fs)
        if es.stop() and "maxfevals" not in es.stop():
            break
    return budget + 1


def es_evals(name, n, x0, sigma, stepsize, batch, target, budget, seed):
    """evorobotpy2's openaies.py: evaluate() and optimize(), wdecay 0, minimising f."""
    f = FUNCTIONS[name]
    center = np.full(n, x0, dtype=np.float64)
    m = np.zeros(n)
    v = np.zeros(n)
    beta1, beta2, epsilon = 0.9, 0.999, 1e-08
    cgen = 0
    evals = 0
    popsize = batch * 2
    while evals < budget:
        rs = np.random.RandomState(seed + cgen * batch)
        samples = rs.randn(batch, n)
        cgen += 1
        fitness = np.zeros(popsize)
        for b in range(batch):
            for bb in range(2):
                cand = center + samples[b] * sigma if bb == 0 else center - samples[b] * sigma
                value = f(cand)
                evals += 1
                if value < target:
                    return evals
                fitness[b * 2 + bb] = -value  # evorobotpy2 maximises
        index = np.argsort(fitness, kind="stable")  # its ascendent_sort: ties in index order
        utilities = np.zeros(popsize)
        for i in range(popsize):
            utilities[index[i]] = i
        utilities /= popsize - 1
        utilities -= 0.5
        weights = np.array([utilities[2 * i] - utilities[2 * i + 1] for i in range(batch)])
        g = np.dot(weights, samples) / popsize
        globalg = -g
        a = stepsize * math.sqrt(1.0 - beta2**cgen) / (1.0 - beta1**cgen)
        m = beta1 * m + (1.0 - beta1) * globalg
        v = beta2 * v + (1.0 - beta2) * (globalg * globalg)
        center += -a * m / (np.sqrt(v) + epsilon)
    return budget + 1


def main():
    which = sys.argv[1] if len(sys.argv) > 1 else "all"
    if which in ("all", "cma"):
        for case in CMA_CASES:
            # Rastrigin is multimodal: some runs stall in a local minimum, so more seeds
            seeds = range(1, 9) if case[0] == "rastrigin" else SEEDS
            evals = sorted(cma_evals(*case, seed) for seed in seeds)
            print("cma %s %d %d" % (case[0], case[1], evals[len(evals) // 2]))
    if which in ("all", "es"):
        for case in ES_CASES:
            evals = sorted(es_evals(*case, seed) for seed in SEEDS)
            print("es %s %d %d" % (case[0], case[1], evals[len(evals) // 2]))


if __name__ == "__main__":
    main()
