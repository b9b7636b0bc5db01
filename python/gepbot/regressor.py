"""``gepbot.Regressor``: Gene Expression Programming for symbolic regression as a scikit-learn
estimator (the evolution itself runs natively, in ``gepbot._native.NativeRegressor``)."""

import keyword
from typing import Any, Dict, List, Optional

import numpy as np
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils import check_random_state
from sklearn.utils.validation import _check_sample_weight, check_is_fitted, validate_data

from ._native import NativeRegressor

__all__ = ["Regressor"]

_FUNCTIONS = {"+", "-", "*", "/", "min", "max", "sin", "cos", "exp", "log", "sqrt", "abs", "neg"}


def _threads(n_jobs: Optional[int]) -> int:
    """The native fit's threads for scikit-learn's ``n_jobs`` (None: 1, -1: every core,
    -2: every core but one, ...)."""
    from joblib import effective_n_jobs

    if n_jobs == 0:
        raise ValueError("n_jobs=0: give a positive count, -1 for every core, or None for 1")
    return int(effective_n_jobs(n_jobs))


def _names(columns: Optional[np.ndarray], d: int, homeotic: int, genes: int) -> List[str]:
    """The variables' names in the expression: a DataFrame's column names where each is an
    identifier that names no function (else x0, x1, ...; x for a single column)."""
    default = ["x"] if d == 1 else [f"x{j}" for j in range(d)]
    if columns is None:
        return default
    reserved = _FUNCTIONS | {"?"} | ({f"A{g + 1}" for g in range(genes)} if homeotic else set())
    names = [str(c) for c in columns]
    ok = all(n.isidentifier() and not keyword.iskeyword(n) and n not in reserved for n in names)
    return names if ok and len(set(names)) == len(names) else default


class Regressor(RegressorMixin, BaseEstimator):
    """Gene Expression Programming for symbolic regression, as a scikit-learn estimator.

    Ferreira's multigenic chromosomes linked by ``linker``, optional random constants ``?``
    (fitted to the data with ``optimize``) and homeotic genes, evaluated natively column by
    column (no Python call per program). Deterministic from ``random_state``, for any
    ``n_jobs``.

    Parameters
    ----------
    functions : str, default="+ - * /"
        The function set, space-separated, from ``+ - * / min max sin cos exp log sqrt abs
        neg`` (division by 0 gives 1, log and sqrt take |x|, exp is capped at e^50).
    head : int, default=7
        Head length of each gene (its tail is ``head * (max arity - 1) + 1``).
    genes : int, default=3
        Genes per chromosome.
    linker : str, default="+"
        The function linking the genes (one of ``functions``).
    constants : int, default=0
        Random numerical constants per gene (0: none); drawn in [-10, 10].
    homeotic : int, default=0
        Homeotic genes (cells) that link the genes instead of ``linker`` (0: none).
    population : int, default=100
        Programs per generation.
    generations : int, default=100
        Generations at most.
    mutation : float, default=0.044
        Mutation rate per position, in [0, 1].
    criterion : {"rmse", "hits"}, default="rmse"
        Fitness (``score`` in earlier versions; ``score(X, y)`` is now R², as in
        scikit-learn): ``1000 / (1 + RMSE)``, or Ferreira's ``m`` per case within ``precision``
        (else ``max(0, m - penalty * |error|)``).
    m : float, default=100.0
        The score of a hit (``criterion="hits"``).
    precision : float, default=1e-4
        The error within which a case is a hit (``criterion="hits"``).
    penalty : float, default=1000.0
        Score lost per unit of error outside ``precision`` (``criterion="hits"``).
    stop : bool, default=True
        Stop at the first perfect fit.
    optimize : int, default=0
        Levenberg-Marquardt steps on each program's constants before it is scored (0: the
        constants stay as evolved). Needs ``constants`` > 0.
    random_state : int, RandomState instance or None, default=None
        The run's seed: an int gives the same program every time (the ``seed`` of earlier
        versions); None draws one from numpy's global generator. The seed used is ``seed_``.
    n_jobs : int or None, default=None
        Threads of the native fit: None is 1, -1 every core (as joblib counts them). The
        result does not depend on it.
    verbose : int, default=0
        0: silent; 1: a line every tenth of the generations; 2: a line per generation.

    Attributes
    ----------
    n_features_in_ : int
        Columns seen in ``fit``.
    feature_names_in_ : ndarray of str
        The columns' names, when ``X`` had string column names (a DataFrame).
    seed_ : int
        The seed the fit ran with.
    pareto_front_ : list of dict
        The final population's non-dominated programs by size and fitness, smallest first:
        ``size``, ``fitness``, ``expression``, ``sympy`` (text).
    """

    def __init__(
        self,
        *,
        functions: str = "+ - * /",
        head: int = 7,
        genes: int = 3,
        linker: str = "+",
        constants: int = 0,
        homeotic: int = 0,
        population: int = 100,
        generations: int = 100,
        mutation: float = 0.044,
        criterion: str = "rmse",
        m: float = 100.0,
        precision: float = 1e-4,
        penalty: float = 1000.0,
        stop: bool = True,
        optimize: int = 0,
        random_state: Any = None,
        n_jobs: Optional[int] = None,
        verbose: int = 0,
    ) -> None:
        self.functions = functions
        self.head = head
        self.genes = genes
        self.linker = linker
        self.constants = constants
        self.homeotic = homeotic
        self.population = population
        self.generations = generations
        self.mutation = mutation
        self.criterion = criterion
        self.m = m
        self.precision = precision
        self.penalty = penalty
        self.stop = stop
        self.optimize = optimize
        self.random_state = random_state
        self.n_jobs = n_jobs
        self.verbose = verbose

    def _native(self, seed: int) -> NativeRegressor:
        return NativeRegressor(
            functions=self.functions,
            head=self.head,
            genes=self.genes,
            linker=self.linker,
            constants=self.constants,
            homeotic=self.homeotic,
            population=self.population,
            generations=self.generations,
            mutation=self.mutation,
            seed=seed,
            score=self.criterion,
            m=self.m,
            precision=self.precision,
            penalty=self.penalty,
            stop=self.stop,
            optimize=self.optimize,
        )

    def _seed(self) -> int:
        if isinstance(self.random_state, (int, np.integer)) and not isinstance(self.random_state, bool):
            if self.random_state < 0:
                raise ValueError(f"random_state={self.random_state}: give a seed of at least 0")
            return int(self.random_state)
        return int(check_random_state(self.random_state).randint(0, 2**31 - 1))

    def fit(self, X: Any, y: Any, sample_weight: Any = None) -> "Regressor":
        """Evolve a program mapping the rows of ``X`` to ``y``; returns the estimator.

        ``X`` is anything scikit-learn takes as a 2-D array (a list, ints, float32, a
        DataFrame, whose column names the expression then uses); ``y`` has one target per
        row; NaN and inf are refused. ``sample_weight`` weighs each row's error. Ctrl-C ends
        the generation in flight: the best program so far is kept on the estimator (it
        predicts) and ``KeyboardInterrupt`` is raised.
        """
        X, y = validate_data(self, X, y, dtype=np.float64, y_numeric=True, order="C")
        y = np.ascontiguousarray(y, dtype=np.float64)
        weights = None
        if sample_weight is not None:
            weights = _check_sample_weight(sample_weight, X, dtype=np.float64, ensure_non_negative=True)
            weights = np.ascontiguousarray(weights)
        seed = self._seed()
        names = _names(getattr(self, "feature_names_in_", None), X.shape[1], self.homeotic, self.genes)
        native = self._native(seed)
        threads = _threads(self.n_jobs)
        callback = self._progress() if self.verbose else None
        # what an earlier fit left goes; a stopped fit keeps its best program so far
        for stale in ("_fitted", "pareto_front_", "seed_"):
            self.__dict__.pop(stale, None)
        try:
            native.fit(X, y, sample_weight=weights, names=names, threads=threads, callback=callback)
        except KeyboardInterrupt:
            if native.is_fitted:
                self._keep(native, seed)
            raise
        self._keep(native, seed)
        return self

    def _keep(self, native: NativeRegressor, seed: int) -> None:
        self._fitted = native
        self.seed_ = seed
        self.pareto_front_ = native.front()

    def _progress(self) -> Any:
        every = 1 if self.verbose >= 2 else max(1, self.generations // 10)

        def show(generation: int, best: float, mean: float) -> None:
            if generation % every == 0 or generation + 1 == self.generations:
                print(f"generation {generation}: best {best:.6g}, mean {mean:.6g}", flush=True)

        return show

    def predict(self, X: Any) -> np.ndarray:
        """The fitted program's predictions for the rows of ``X`` (the columns of ``fit``)."""
        check_is_fitted(self, "_fitted")
        X = validate_data(self, X, dtype=np.float64, order="C", reset=False)
        return self._fitted.predict(X)

    def predict_front(self, X: Any, index: int) -> np.ndarray:
        """The predictions of ``pareto_front_[index]`` for the rows of ``X``."""
        check_is_fitted(self, "_fitted")
        X = validate_data(self, X, dtype=np.float64, order="C", reset=False)
        return self._fitted.predict(X, front=index)

    def __sklearn_is_fitted__(self) -> bool:
        return hasattr(self, "_fitted")

    @property
    def expression(self) -> str:
        """The fitted program (variables by column name, or ``x`` / ``x0``, ``x1``, ...)."""
        check_is_fitted(self, "_fitted")
        return self._fitted.expression

    @property
    def fitness(self) -> float:
        """Its fitness on the training cases by ``criterion`` (1000 / (1 + RMSE) by default)."""
        check_is_fitted(self, "_fitted")
        return self._fitted.fitness

    @property
    def size(self) -> int:
        """Its size (nodes of its genes' ORFs)."""
        check_is_fitted(self, "_fitted")
        return self._fitted.size

    @property
    def generations_run(self) -> int:
        """Generations run (fewer than asked after a perfect fit or Ctrl-C)."""
        check_is_fitted(self, "_fitted")
        return self._fitted.generations_run

    def sympy(self, index: Optional[int] = None) -> Any:
        """The fitted program (or ``pareto_front_[index]``) as a sympy expression (needs
        sympy); its protections left out: ``x / y`` as written, ``log(Abs(x))``,
        ``sqrt(Abs(x))``, ``exp`` uncapped."""
        check_is_fitted(self, "_fitted")
        import sympy

        text = self._fitted.sympy_text if index is None else self.pareto_front_[index]["sympy"]
        names = self._fitted.state()["names"]
        symbols = {n: sympy.Symbol(n) for n in names}
        return sympy.sympify(text, locals=symbols)

    def __getstate__(self) -> Dict[str, Any]:
        state = dict(super().__getstate__())
        fitted = state.pop("_fitted", None)
        if fitted is not None:
            state["_fitted_state"] = fitted.state()
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        saved = state.pop("_fitted_state", None)
        super().__setstate__(state)
        if saved is not None:
            self._fitted = self._native(self.seed_).restore(saved)
