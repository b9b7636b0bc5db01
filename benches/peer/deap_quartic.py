"""Koza's quartic x^4 + x^3 + x^2 + x in DEAP's gp module, the set-up of gep-core's
examples/gp_quartic.rs: 20 points evenly spaced in [-1, 1], F = {+, -, *, protected /},
T = {x}, population 500, 50 generations, ramped half-and-half (depths 2-6), tournament 7,
90% crossover (cxOnePointLeafBiased, 10% of points at terminals), depth limit 17, no
mutation, no elitism. Prints per seed: seed, seconds, best-of-run error, hits, all hit."""
import operator
import random
import sys
import time

from deap import base, creator, gp, tools

XS = [-1.0 + 2.0 * i / 19.0 for i in range(20)]
HIT = 0.01


def protected_div(a, b):
    return 1.0 if b == 0 else a / b


pset = gp.PrimitiveSet("MAIN", 1)
for f in (operator.add, operator.sub, operator.mul, protected_div):
    pset.addPrimitive(f, 2)
pset.renameArguments(ARG0="x")
creator.create("FitnessMin", base.Fitness, weights=(-1.0,))
creator.create("Individual", gp.PrimitiveTree, fitness=creator.FitnessMin)


def errors(ind):
    f = gp.compile(ind, pset)
    out = []
    for x in XS:
        try:
            e = abs(f(x) - (x**4 + x**3 + x**2 + x))
        except (OverflowError, ValueError):
            e = 1e12
        out.append(e if e == e and e != float("inf") else 1e12)
    return out


def evaluate(ind):
    return (sum(errors(ind)),)


tb = base.Toolbox()
tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=2, max_=6)
tb.register("individual", tools.initIterate, creator.Individual, tb.expr)
tb.register("population", tools.initRepeat, list, tb.individual)
tb.register("evaluate", evaluate)
tb.register("select", tools.selTournament, tournsize=7)
tb.register("mate", gp.cxOnePointLeafBiased, termpb=0.1)
tb.decorate("mate", gp.staticLimit(key=operator.attrgetter("height"), max_value=17))


def run(seed):
    random.seed(seed)
    pop = tb.population(n=500)
    best = None
    for g in range(50):
        if g > 0:
            off = [tb.clone(i) for i in tb.select(pop, len(pop))]
            for k in range(1, len(off), 2):
                if random.random() < 0.9:
                    off[k - 1], off[k] = tb.mate(off[k - 1], off[k])
                    del off[k - 1].fitness.values, off[k].fitness.values
            pop = off
        for ind in pop:
            if not ind.fitness.valid:
                ind.fitness.values = tb.evaluate(ind)
        b = min(pop, key=lambda i: i.fitness.values[0])
        if best is None or b.fitness.values[0] < best.fitness.values[0]:
            best = tb.clone(b)
    return best


for seed in [int(s) for s in sys.argv[1:]] or [1]:
    start = time.perf_counter()
    best = run(seed)
    seconds = time.perf_counter() - start
    e = errors(best)
    hits = sum(1 for v in e if v <= HIT)
    print(f"{seed} {seconds:.6f} {sum(e):.6f} {hits} {str(hits == 20).lower()}")
