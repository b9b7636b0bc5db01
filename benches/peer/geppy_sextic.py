"""Ferreira's sextic x^6 - 2x^4 + x^2 in geppy (Python GEP on DEAP), set up as gep-core's
examples/symbolic_regression.rs: the same 20 fitness cases (read from the file that
`symbolic_regression --cases` writes), F = {+, -, *, protected /}, T = {x}, 3 genes of head 7
linked by +, population 100, 100 generations (the initial one included), roulette selection
with one elite, mutation 0.044 per position, inversion, IS, RIS and gene transposition 0.1, one-
and two-point recombination 0.3, gene recombination 0.1, and the same fitness: per case
max(0, 100 - 1000 |error|), a hit within 1e-4 scoring 100, so 2000 is a perfect score.
Usage: geppy_sextic.py CASES SEED...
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


def read_cases(path):
    """The `x y` pairs of gep-core's example, and its M, precision and penalty."""
    xs, ys, m, precision, penalty = [], [], None, None, None
    for line in open(path):
        words = line.split()
        if line.startswith("#"):
            m, precision, penalty = float(words[2]), float(words[4]), float(words[6])
        elif words:
            xs.append(float(words[0]))
            ys.append(float(words[1]))
    return xs, ys, m, precision, penalty


def run(seed, cases):
    xs, ys, m, precision, penalty = cases
    random.seed(seed)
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
            try:
                err = abs(f(x) - y)
            except OverflowError:
                err = float("inf")
            # an infinite or NaN error scores 0, as in gep-core: max(0, nan) is 0
            total += m if err <= precision else max(0.0, m - penalty * err)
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
    cases = read_cases(sys.argv[1])
    for seed in [int(s) for s in sys.argv[2:]] or [1, 2, 3]:
        secs, best = run(seed, cases)
        print(f"{seed} {secs:.4f} {best:.2f}")
