"""gepbot.Regressor as scikit-learn expects an estimator (issue 42, items 1 to 3): its
parameters, check_estimator, Pipeline / clone / cross_val_score / GridSearchCV, pickling,
inputs as check_X_y takes them, the Pareto front, sympy and fitted constants."""

import pickle
import warnings

import numpy as np
import pytest

sklearn = pytest.importorskip("sklearn")

from sklearn.base import clone  # noqa: E402
from sklearn.exceptions import NotFittedError  # noqa: E402
from sklearn.model_selection import GridSearchCV, cross_val_score  # noqa: E402
from sklearn.pipeline import make_pipeline  # noqa: E402
from sklearn.preprocessing import StandardScaler  # noqa: E402
from sklearn.utils.estimator_checks import check_estimator  # noqa: E402

import gepbot  # noqa: E402


def data(n=60, d=2, seed=3):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-2, 2, size=(n, d))
    return x, x[:, 0] ** 2 + x[:, 1]


def test_every_constructor_argument_is_a_readable_parameter():
    r = gepbot.Regressor(head=5, genes=2, random_state=4, n_jobs=2, verbose=0)
    params = r.get_params()
    assert params["head"] == 5 and r.head == 5 and r.genes == 2
    assert {"random_state", "n_jobs", "verbose", "criterion", "m", "precision", "penalty", "stop", "optimize"} <= set(params)
    r.set_params(head=9)
    assert r.head == 9
    c = clone(r)
    assert c.get_params() == r.get_params() and c is not r
    assert "head=9" in repr(r)


# only the array-API check is skipped, by scikit-learn itself: it runs only with
# SCIPY_ARRAY_API=1 and an array library (the estimator takes numpy arrays)
SKIPPED_BY_SKLEARN = {"check_array_api_input"}


def test_check_estimator_passes():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        results = check_estimator(gepbot.Regressor(), on_fail=None)
    failed = [(r["check_name"], str(r["exception"])) for r in results if r["status"] == "failed"]
    skipped = {r["check_name"] for r in results if r["status"] == "skipped"}
    assert not failed, failed
    assert skipped <= SKIPPED_BY_SKLEARN, skipped
    assert len(results) > 40


def test_pipeline_cross_val_score_with_two_jobs_and_grid_search():
    x, y = data(80)
    pipe = make_pipeline(StandardScaler(), gepbot.Regressor(generations=30, random_state=1))
    scores = cross_val_score(pipe, x, y, cv=3, n_jobs=2)
    assert scores.shape == (3,) and np.isfinite(scores).all()
    again = cross_val_score(pipe, x, y, cv=3, n_jobs=1)
    assert np.array_equal(scores, again), "the same folds and seed give the same scores in processes"
    grid = GridSearchCV(gepbot.Regressor(generations=20, random_state=1), {"head": [3, 6]}, cv=2).fit(x, y)
    assert grid.best_params_["head"] in (3, 6)
    assert grid.best_estimator_.predict(x).shape == (80,)


def test_random_state_and_n_jobs_give_the_same_program():
    x, y = data()
    a = gepbot.Regressor(population=150, generations=60, random_state=5).fit(x, y)
    b = gepbot.Regressor(population=150, generations=60, random_state=5, n_jobs=2).fit(x, y)
    c = gepbot.Regressor(population=150, generations=60, random_state=5, n_jobs=-1).fit(x, y)
    assert a.expression == b.expression == c.expression and a.fitness == b.fitness
    assert a.seed_ == 5
    d = gepbot.Regressor(population=150, generations=60, random_state=np.random.RandomState(0)).fit(x, y)
    assert isinstance(d.seed_, int)
    with pytest.raises(ValueError, match="n_jobs=0"):
        gepbot.Regressor(n_jobs=0).fit(x, y)


def test_not_fitted_is_sklearns_error_and_score_is_r2():
    x, y = data()
    r = gepbot.Regressor(generations=40, random_state=2)
    with pytest.raises(NotFittedError):
        r.predict(x)
    with pytest.raises(NotFittedError):
        r.expression
    r.fit(x, y)
    pred = r.predict(x)
    r2 = 1 - ((y - pred) ** 2).sum() / ((y - y.mean()) ** 2).sum()
    assert r.score(x, y) == pytest.approx(r2)


def test_a_pickled_estimator_predicts_as_the_fitted_one():
    x, y = data()
    r = gepbot.Regressor(constants=3, generations=40, random_state=3).fit(x, y)
    back = pickle.loads(pickle.dumps(r))
    assert back.expression == r.expression and back.fitness == r.fitness
    assert np.array_equal(back.predict(x), r.predict(x))
    assert back.pareto_front_ == r.pareto_front_
    unfitted = pickle.loads(pickle.dumps(gepbot.Regressor(head=4)))
    assert unfitted.head == 4
    with pytest.raises(NotFittedError):
        unfitted.predict(x)

    class Mine(gepbot.Regressor):
        pass

    assert Mine(head=3).fit(x, y).head == 3


def test_verbose_prints_progress(capsys):
    x, y = data()
    gepbot.Regressor(generations=20, stop=False, random_state=1, verbose=1).fit(x, y)
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("generation 0: best") and len(lines) == 11
    gepbot.Regressor(generations=20, random_state=1).fit(x, y)
    assert capsys.readouterr().out == ""


def test_sample_weight_weighs_the_rows():
    x, y = data(40)
    y2 = y.copy()
    y2[20:] = 100.0  # the last rows follow another law
    w = np.r_[np.ones(20), np.zeros(20)]
    weighted = gepbot.Regressor(population=200, generations=100, random_state=1).fit(x, y2, sample_weight=w)
    plain = gepbot.Regressor(population=200, generations=100, random_state=1).fit(x, y2)
    err = lambda r: float(np.abs(r.predict(x[:20]) - y[:20]).mean())  # noqa: E731
    assert err(weighted) < 0.5 * err(plain)
    ones = gepbot.Regressor(generations=40, random_state=1).fit(x, y, sample_weight=np.ones(40))
    none = gepbot.Regressor(generations=40, random_state=1).fit(x, y)
    assert ones.expression == none.expression
    with pytest.raises(ValueError):
        gepbot.Regressor().fit(x, y, sample_weight=-np.ones(40))


# item 2: inputs


def test_lists_ints_float32_and_one_column():
    x, y = data(30)
    ref = gepbot.Regressor(generations=30, random_state=1).fit(x, y)
    same = gepbot.Regressor(generations=30, random_state=1).fit(x.astype(np.float64).tolist(), list(y))
    assert same.expression == ref.expression
    xi = np.arange(30).reshape(15, 2)
    gepbot.Regressor(generations=5, random_state=1).fit(xi, xi.sum(axis=1))
    gepbot.Regressor(generations=5, random_state=1).fit(x.astype(np.float32), y.astype(np.float32))
    one = gepbot.Regressor(generations=5, random_state=1).fit(x[:, :1], y)
    assert "x" in one.expression and one.n_features_in_ == 1


def test_a_dataframe_names_the_variables():
    pd = pytest.importorskip("pandas")
    rng = np.random.default_rng(1)
    df = pd.DataFrame(rng.uniform(-1, 1, size=(50, 2)), columns=["mass", "speed"])
    y = df["mass"] * df["speed"] + df["speed"]
    r = gepbot.Regressor(population=200, generations=200, random_state=1).fit(df, y)
    assert list(r.feature_names_in_) == ["mass", "speed"]
    assert "mass" in r.expression or "speed" in r.expression
    assert "x0" not in r.expression
    with pytest.raises(ValueError, match="feature names"):
        r.predict(df.rename(columns={"mass": "weight"}))
    # names that are no identifiers, or a function's, fall back to x0, x1
    odd = pd.DataFrame(df.values, columns=["a b", "sin"])
    assert "x" in gepbot.Regressor(generations=20, random_state=1).fit(odd, y).expression


def test_nan_inf_and_another_column_count_are_refused():
    x, y = data(30)
    bad = y.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        gepbot.Regressor().fit(x, bad)
    bad[3] = np.inf
    with pytest.raises(ValueError, match="infinity"):
        gepbot.Regressor().fit(x, bad)
    xb = x.copy()
    xb[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        gepbot.Regressor().fit(xb, y)
    r = gepbot.Regressor(generations=5, random_state=1).fit(x, y)
    with pytest.raises(ValueError, match="features"):
        r.predict(x[:, :1])
    with pytest.raises(ValueError, match="NaN"):
        r.predict(xb)
    with pytest.raises(ValueError):
        gepbot.Regressor().fit(x, y[:10])


# item 3: the Pareto front, sympy and fitted constants


def test_the_pareto_front_trades_size_for_fitness():
    x, y = data(60)
    r = gepbot.Regressor(functions="+ - * /", population=200, generations=80, random_state=2).fit(x, y)
    front = r.pareto_front_
    assert len(front) >= 2
    sizes = [p["size"] for p in front]
    fits = [p["fitness"] for p in front]
    assert sizes == sorted(sizes) and len(set(sizes)) == len(sizes)
    assert all(a < b for a, b in zip(fits, fits[1:]))
    assert fits[-1] == pytest.approx(r.fitness)
    for i, p in enumerate(front):
        rmse = float(np.sqrt(np.mean((r.predict_front(x, i) - y) ** 2)))
        assert p["fitness"] == pytest.approx(1000 / (1 + rmse))


def test_sympy_export_computes_what_the_program_does():
    sympy = pytest.importorskip("sympy")
    x, y = data(60)
    r = gepbot.Regressor(functions="+ - * sin", constants=4, population=200, generations=100, random_state=4).fit(x, y)
    e = r.sympy()
    f = sympy.lambdify([sympy.Symbol("x0"), sympy.Symbol("x1")], e, "numpy")
    assert np.allclose(np.broadcast_to(f(x[:, 0], x[:, 1]), (60,)), r.predict(x))
    assert r.sympy(0) == sympy.sympify(r.pareto_front_[0]["sympy"], locals={"x0": sympy.Symbol("x0"), "x1": sympy.Symbol("x1")})


def test_fitted_constants_recover_the_coefficients():
    rng = np.random.default_rng(7)
    x = rng.uniform(-2, 2, size=(60, 1))
    y = 2.7 * x[:, 0] ** 2 - 1.3 * x[:, 0]
    kw = dict(functions="+ - *", constants=3, population=100, generations=40, random_state=1)
    plain = gepbot.Regressor(**kw).fit(x, y)
    fitted = gepbot.Regressor(optimize=10, **kw).fit(x, y)
    rmse = lambda r: float(np.sqrt(np.mean((r.predict(x) - y) ** 2)))  # noqa: E731
    assert rmse(fitted) < 1e-6 < rmse(plain), (fitted.expression, plain.expression)
    assert fitted.fitness == pytest.approx(1000.0)
    back = pickle.loads(pickle.dumps(fitted))
    assert np.array_equal(back.predict(x), fitted.predict(x))
