"""gepbot for Python: evolve robot controllers with Gene Expression Programming.

The same engine, worlds and run files as the ``gepbot`` command (a Rust extension built with
PyO3 and maturin): a run evolved here is the same bytes as the CLI's for the same config and
seed, and every run file the CLI writes (a killed one too) opens here.

>>> import gepbot
>>> run = gepbot.evolve("configs/smoke.toml", out="runs/smoke.mcap", force=True)
>>> run.generations()          # a pandas DataFrame (a list of dicts without pandas)
>>> best = run.best()          # the last generation's best controller of run 0
>>> best.expression, best.fitness, best.evaluate("room3")
>>> best.replay()["position"]  # numpy arrays of the episode
"""

from os import PathLike
from typing import Any, Dict, List, Optional, Union

from ._native import (
    Controller,
    Program,
    RunFile,
    __version__,
    configs,
    evolve_config,
    open,
    worlds,
)
from . import _native
from .regressor import Regressor

__all__ = ["Controller", "Program", "Regressor", "RunFile", "__version__", "configs", "evolve", "evolve_program", "make_env", "open", "report", "study", "worlds"]


def evolve(
    config: Optional[Union[str, "PathLike[str]", Dict[str, Any]]] = None,
    *,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    generations: Optional[int] = None,
    out: Optional[Union[str, "PathLike[str]"]] = None,
    overrides: Optional[Dict[str, Any]] = None,
    force: bool = False,
    callback: Optional[Any] = None,
    resume: Optional[Union[str, "PathLike[str]"]] = None,
) -> RunFile:
    """Run a config as ``gepbot evolve`` does and return the run file it wrote, opened.

    Parameters:
        config: a TOML file's path, the name of a shipped config (``"smoke"``: see
            ``configs()``), or a dict in the TOML's shape (built-in worlds, or world files by
            absolute path); may be left out with ``resume`` (the recorded config).
        runs: independent runs (default: the config's ``runs``).
        seed: the base seed (default: the config's ``seed``).
        threads: worker threads (default: every core); results do not depend on it.
        generations: generations per run (default: the config's).
        out: the run file; defaults to ``runs/<config stem>.mcap`` (resumed: the partial
            file's target) and is never replaced unless ``force``.
        overrides: config keys set as ``--set`` does (``{"grid.heading": "compass"}``).
        force: replace an existing ``out``.
        callback: ``callback(stats)`` sees each generation of each run as it ends (a dict:
            run, generation, best, mean, median, worst, evaluations, successes, expression);
            an exception in it is raised after the run file is written.
        resume: a partial file (``NAME.partial.mcap``) to continue: its finished generations
            are kept and the runs go on from there.

    The interpreter's lock is released while it runs. Ctrl-C stops it as it stops the CLI:
    ``KeyboardInterrupt`` is raised, the partial file keeps every finished generation (it
    reads back with ``complete == False``) and ``evolve(resume=...)`` continues it, as the
    message says. Errors are ``ValueError`` with the CLI's one-line message, in Python terms
    (``force=True``, ``resume=``).
    """
    return evolve_config(
        config,
        runs=runs,
        seed=seed,
        threads=threads,
        generations=generations,
        out=out,
        overrides=overrides,
        force=force,
        callback=callback,
        resume=resume,
    )


def evolve_program(
    fitness: Any,
    *,
    inputs: int = 1,
    functions: str = "+ - * /",
    head: int = 7,
    genes: int = 3,
    linker: str = "+",
    constants: int = 0,
    population: int = 100,
    generations: int = 100,
    mutation: float = 0.044,
    target: Optional[float] = None,
    seed: int = 1,
) -> Program:
    """Evolve programs scored by a Python function and return the best (a ``Program``).

    Parameters:
        fitness: ``fitness(program) -> float``, higher is better; ``program(X)`` runs the
            program on the rows of ``X`` (n x inputs), ``program.expression`` reads it. An
            exception in it ends the run and is raised here.
        inputs: the programs' variables (``x``, or ``x0``, ``x1``, ...).
        functions: the function set, from ``+ - * / min max sin cos exp log sqrt abs neg``.
        head: head length of each gene.
        genes: genes per chromosome.
        linker: the function linking the genes (one of ``functions``).
        constants: random numerical constants per gene (0: none).
        population: programs per generation.
        generations: generations at most.
        mutation: mutation rate per position, in [0, 1].
        target: stop once the best fitness reaches it (default: run every generation).
        seed: the run's seed; the same seed gives the same program.

    Each evaluation is one Python call plus what the function does (see README); use
    ``Regressor`` where the fitness is an error over arrays. Ctrl-C ends the generation in
    flight and raises ``KeyboardInterrupt`` whose ``program`` is the best of the last finished
    generation (None in the first).
    """
    return _native.evolve_program(
        fitness, inputs=inputs, functions=functions, head=head, genes=genes, linker=linker,
        constants=constants, population=population, generations=generations,
        mutation=mutation, target=target, seed=seed,
    )


def report(
    paths: List[Union[str, "PathLike[str]"]],
    compare: Optional[List[Union[str, "PathLike[str]"]]] = None,
    generations: Optional[int] = None,
) -> Dict[str, Any]:
    """The study's statistics of one experiment's run files, as ``gepbot report --json``.

    Parameters:
        paths: the experiment's run files.
        compare: another experiment's run files: adds the Mann-Whitney comparison.
        generations: read each run up to this many generations (default: all recorded).

    Returns ``{"experiments": [...], "comparison": {...} or None}``.
    """
    return _native.report(paths, compare=compare, generations=generations)


def study(
    out: Union[str, "PathLike[str]"],
    *,
    scale: float = 1.0,
    only: Optional[List[str]] = None,
    configs: Optional[Union[str, "PathLike[str]"]] = None,
    threads: Optional[int] = None,
    report_only: bool = False,
    beyond: bool = False,
) -> Dict[str, Any]:
    """The whole study, as ``gepbot study`` runs it, writing ``out/REPORT.md``; returns its
    results (every claim's verdict and every experiment's tables), the same data ``gepbot
    study --json`` prints.

    Parameters:
        out: the study's folder; a stopped study continues where it stopped when called
            again with the same folder.
        scale: the fraction of each experiment's runs and generations (1: the full study).
        only: the experiments to run (default: the study's own).
        configs: the folder of the experiments' configs (default: ``configs``).
        threads: worker threads (default: every core); results do not depend on it.
        report_only: only write the report (and return the results) of the run files
            already in ``out``.
        beyond: the experiments beyond the study too (the reality gap, teams, networks).
    """
    return _native.study(
        out,
        scale=scale,
        only=only,
        configs=configs,
        threads=threads,
        report_only=report_only,
        beyond=beyond,
    )


def make_env(config: Any, world: Optional[str] = None, **kwargs: Any) -> Any:
    """A Gymnasium environment of a gepbot config (``pip install ./python[gym]``): see
    :func:`gepbot.envs.make_env`."""
    from .envs import make_env as make

    return make(config, world, **kwargs)


from ._registry import register as _register  # noqa: E402

_register()  # gymnasium.make("gepbot/Forage-v0") once gepbot is imported
