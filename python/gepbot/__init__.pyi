from os import PathLike
from typing import Any, Dict, List, Optional, Union, final

import numpy as np

__version__: str
__all__ = ["Controller", "Program", "Regressor", "RunFile", "__version__", "configs", "evolve", "evolve_program", "make_env", "open", "report", "study", "worlds"]

@final
class Controller:
    """A run's best controller."""

    @property
    def expression(self) -> str:
        """Its expression."""
    @property
    def karva(self) -> str:
        """Its genes in Karva notation."""
    @property
    def fitness(self) -> float:
        """Its recorded fitness."""
    @property
    def generation(self) -> int:
        """The generation it is the best of."""
    @property
    def weights(self) -> Optional[np.ndarray]:
        """A network's weights (``kind = "neural"``: each hidden unit's bias and input
        weights, then each output's bias and hidden weights), or None for a GEP controller."""
    def evaluate(self, world: Optional[str] = None) -> float:
        """Its fitness in the training world, or in ``world``."""
    def replay(self, world: Optional[str] = None) -> Dict[str, Union[np.ndarray, float]]:
        """Its episode from the first start as numpy arrays: ``time`` (s), ``position``
        (n x 2, m), ``heading`` (rad), ``readings`` (n x 8, continuous worlds; NaN at the start pose), ``gene`` (the
        gene whose result drove each step), ``action`` (n x 2: each step's command as an index
        into ``action_names``, the alphabet's terminals; the second column is the right wheel
        of differential drive; -1: none), and ``fitness``."""
    def act(self, observation: Any) -> Union[int, np.ndarray]:
        """The action it takes on a ``gepbot.envs`` observation of its task: an index into
        the environment's ``action_names``, or the two wheel speeds under differential drive."""

@final
class RunFile:
    """An opened run file (a killed one too)."""

    @property
    def path(self) -> PathLike[str]:
        """The file's path."""
    @property
    def config(self) -> Dict[str, Any]:
        """The recorded config, as a dict."""
    @property
    def truncated(self) -> bool:
        """Whether the file's bytes end early (a killed process); a run stopped by Ctrl-C
        closes its file cleanly: see ``complete``."""
    @property
    def complete(self) -> bool:
        """Whether every run the file records ended (False for a stopped or killed run)."""
    def runs(self) -> List[int]:
        """The runs in the file, by index."""
    def generations(self, *, as_dicts: bool = False) -> Any:
        """One row per run and generation with the columns of ``report --csv``'s
        generations.csv: a pandas DataFrame, or a list of dicts without pandas (or with
        ``as_dicts=True``)."""
    def best(self, run: int = 0, generation: Optional[int] = None) -> Controller:
        """The best controller of ``run`` at ``generation`` (default: the last recorded)."""

def evolve(
    config: Optional[Union[str, PathLike[str], Dict[str, Any]]] = None,
    *,
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    generations: Optional[int] = None,
    out: Optional[Union[str, PathLike[str]]] = None,
    overrides: Optional[Dict[str, Any]] = None,
    force: bool = False,
    callback: Optional[Any] = None,
    resume: Optional[Union[str, PathLike[str]]] = None,
) -> RunFile:
    """Run a config as ``gepbot evolve`` does (or continue the partial file ``resume``) and
    return the run file it wrote, opened; ``callback(stats)`` sees each generation of each
    run as it ends."""

def configs() -> Dict[str, str]:
    """The shipped configs: each name and its TOML text (``evolve(name)`` runs one)."""

def make_env(config: Any, world: Optional[str] = None, **kwargs: Any) -> Any:
    """A Gymnasium environment of a gepbot config, a registered id's name, a RunFile or a
    Controller (``pip install ./python[gym]``; see ``gepbot.envs.make_env``)."""

def open(path: Union[str, PathLike[str]]) -> RunFile:
    """Open any run file (a killed one too)."""

def worlds() -> List[Dict[str, Any]]:
    """The built-in worlds, as ``gepbot worlds --json`` lists them."""

def report(
    paths: List[Union[str, PathLike[str]]],
    compare: Optional[List[Union[str, PathLike[str]]]] = None,
    generations: Optional[int] = None,
) -> Dict[str, Any]:
    """The study's statistics of one experiment's run files, and with ``compare`` (another
    experiment's files) the Mann-Whitney comparison, as ``gepbot report --json`` gives them:
    ``{"experiments": [...], "comparison": {...} or None}``."""

def study(
    out: Union[str, PathLike[str]],
    *,
    scale: float = 1.0,
    only: Optional[List[str]] = None,
    configs: Optional[Union[str, PathLike[str]]] = None,
    threads: Optional[int] = None,
    report_only: bool = False,
    beyond: bool = False,
) -> Dict[str, Any]:
    """The whole study (or the experiments ``only``) into ``out`` at ``scale``, as ``gepbot
    study`` runs it, writing ``out/REPORT.md``; its results (every claim's verdict and every
    experiment's tables), the same data ``gepbot study --json`` prints. ``report_only``:
    only the report of the run files already in ``out``; ``beyond``: the experiments beyond the
    study (the reality gap, teams, ...) too, which otherwise run only when ``only`` names them. A stopped study continues where it
    stopped when called again."""

from .regressor import Regressor as Regressor

@final
class Program:
    """A program evolved by ``evolve_program``: callable on an array of inputs (n x d)."""

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """Its outputs for the rows of ``X``."""
    @property
    def expression(self) -> str:
        """Its expression."""
    @property
    def size(self) -> int:
        """Its size (nodes of its ORFs)."""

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
    """Evolve programs of ``inputs`` variables scored by a Python function
    ``fitness(program) -> float`` (higher is better; ``target`` stops early) and return the best.
    Each evaluation is one Python call plus what the function does (see README); an exception
    in ``fitness`` ends the run and is raised here. Ctrl-C ends the generation in flight and
    raises ``KeyboardInterrupt`` whose ``program`` is the best of the last finished
    generation (None in the first). Deterministic from ``seed``."""
