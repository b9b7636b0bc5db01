"""Ferreira's sextic x^6 - 2x^4 + x^2 in geppy (Python GEP on DEAP), set up as gep-core's
examples/symbolic_regression.rs: 20 random points in [-1, 1], F = {+, -, *, protected /},
T = {x}, 3 genes of head 7 linked by +, population 100, 100 generations (the initial one
included), roulette selection with one elite, mutation 0.044 per position, inversion, IS, RIS
and gene transposition 0.1, one- and two-point recombination 0.3, gene recombination 0.1,
Ferreira's fitness (100 per case less the absolute error, a hit within 0.01 scoring 100).
Prints one line per seed: seed, seconds for the whole run, best fitness."""
import operator
import random
import sys
import time
import warnings

warnings.filterwarnings("ignore")
import geppy as gep  # noqa: E402
from deap import base, creator, tools  # noqa: E402


def linked_sum(*genes):
    return sum(genes)


def protected_div(a, b):
    return 1.0 if b == 0 else a / b


def run(seed):
    random.seed(seed)
    xs = [random.uniform(-1, 1) for _ in range(20)]
    ys = [x**6 - 2 * x**4 + x**2 for x in xs]
    pset = gep.PrimitiveSet("Main", input_names=["x"])
    for f in (operator.add, operator.sub, operator.mul, protected_div):
        pset.add_function(f, 2)
    if not hasattr(creator, "FitnessMax"):
        creator.create("FitnessMax", base.Fitness, weights=(1,))
        creator.create("Individual", gep.Chromosome, fitness=creator.FitnessMax)
    tb = gep.Toolbox()
    tb.register("gene_gen", gep.Gene, pset=pset, head_length=7)
    tb.register("individual", creator.Individual, gene_gen=tb.gene_gen, n_genes=3, linker=linked_sum)
    tb.register("population", tools.initRepeat, list, tb.individual)
    tb.register("compile", gep.compile_, pset=pset)

    def evaluate(ind):
        f = tb.compile(ind)
        total = 0.0
        for x, y in zip(xs, ys):
            err = abs(f(x) - y)
            total += 100.0 if err < 0.01 else max(0.0, 100.0 - err)
        return (total,)

    tb.register("evaluate", evaluate)
    tb.register("select", tools.selRoulette)
    tb.register("mut_uniform", gep.mutate_uniform, pset=pset, ind_pb=0.044, pb=1)
    tb.register("mut_invert", gep.invert, pb=0.1)
    tb.register("mut_is_transpose", gep.is_transpose, pb=0.1)
    tb.register("mut_ris_transpose", gep.ris_transpose, pb=0.1)
    tb.register("mut_gene_transpose", gep.gene_transpose, pb=0.1)
    tb.register("cx_1p", gep.crossover_one_point, pb=0.3)
    tb.register("cx_2p", gep.crossover_two_point, pb=0.3)
    tb.register("cx_gene", gep.crossover_gene, pb=0.1)
    start = time.perf_counter()
    pop = tb.population(n=100)
    hof = tools.HallOfFame(1)
    gep.gep_simple(pop, tb, n_generations=99, n_elites=1, stats=None, hall_of_fame=hof, verbose=False)
    return time.perf_counter() - start, hof[0].fitness.values[0]


if __name__ == "__main__":
    for seed in [int(s) for s in sys.argv[1:]] or [1, 2, 3]:
        secs, best = run(seed)
        print(f"{seed} {secs:.4f} {best:.2f}")
