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
    evolve_program,
    open,
    report,
    study,
    worlds,
)
from .regressor import Regressor

__all__ = ["Controller", "Program", "Regressor", "RunFile", "__version__", "configs", "evolve", "evolve_program", "open", "report", "study", "worlds"]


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
