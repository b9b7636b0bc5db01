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
    Regressor,
    RunFile,
    __version__,
    evolve_config,
    evolve_program,
    open,
    report,
    study,
    worlds,
)

__all__ = ["Controller", "Program", "Regressor", "RunFile", "__version__", "evolve", "evolve_program", "make_env", "open", "report", "study", "worlds"]


def evolve(
    config: Union[str, "PathLike[str]", Dict[str, Any]],
    *,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    generations: Optional[int] = None,
    out: Optional[Union[str, "PathLike[str]"]] = None,
    overrides: Optional[Dict[str, Any]] = None,
    force: bool = False,
    callback: Optional[Any] = None,
) -> RunFile:
    """Run a config as ``gepbot evolve`` does and return the run file it wrote, opened.

    ``config`` is a TOML file's path or a dict in the TOML's shape (built-in worlds, or world
    files by absolute path). ``overrides`` sets config keys as ``--set`` does
    (``{"grid.heading": "compass"}``). The interpreter's lock is released while it runs;
    Ctrl-C stops it as it stops the CLI (``KeyboardInterrupt``; the partial file keeps every
    finished generation). ``out`` defaults to ``runs/<config stem>.mcap`` and is never
    replaced unless ``force``. ``callback(stats)``, when given, sees each generation of each
    run as it ends (a dict: run, generation, best, mean, median, worst, evaluations,
    successes, expression); an exception in it is raised after the run file is written.
    Errors are ``ValueError`` with the CLI's one-line message.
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
    )


def make_env(config: Any, world: Optional[str] = None, **kwargs: Any) -> Any:
    """A Gymnasium environment of a gepbot config (``pip install ./python[gym]``): see
    :func:`gepbot.envs.make_env`."""
    from .envs import make_env as make

    return make(config, world, **kwargs)


from ._registry import register as _register  # noqa: E402

_register()  # gymnasium.make("gepbot/Forage-v0") once gepbot is imported
