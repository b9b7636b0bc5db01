"""The Python package against the CLI: the same engine and bytes, the same run files, the
same errors (as ValueError with the CLI's one-line message), and no crash of the interpreter."""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import gepbot

ROOT = Path(__file__).resolve().parents[2]
GEPBOT = os.environ.get("GEPBOT", str(ROOT / "target" / "release" / "gepbot"))
SMOKE = str(ROOT / "configs" / "smoke.toml")


@pytest.fixture(autouse=True)
def fixed_clock(monkeypatch):
    # the run file records wall-clock times; fixed, a run is the same bytes every time
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")


def test_a_run_from_python_is_the_clis_bytes(tmp_path):
    py = gepbot.evolve(SMOKE, out=tmp_path / "py.mcap", seed=7, threads=2)
    cli = tmp_path / "cli.mcap"
    subprocess.run(
        [GEPBOT, "evolve", "--config", SMOKE, "--seed", "7", "--threads", "1", "--quiet", "--out", str(cli)],
        check=True,
        cwd=ROOT,
        env={**os.environ, "SOURCE_DATE_EPOCH": "1700000000"},
    )
    assert Path(py.path).read_bytes() == cli.read_bytes()


def test_generations_runs_config_and_the_best(tmp_path):
    run = gepbot.evolve(SMOKE, out=tmp_path / "s.mcap", generations=5, runs=3)
    assert run.runs() == [0, 1, 2]
    assert run.config["name"] == "smoke"
    rows = run.generations(as_dicts=True)
    assert len(rows) == 15
    assert list(rows[0]) == [
        "experiment", "run", "seed", "generation", "best", "mean", "median", "worst",
        "evaluations", "computed", "successes", "mean_size",
    ]
    df = run.generations()
    pandas = pytest.importorskip("pandas")
    assert isinstance(df, pandas.DataFrame) and df.shape == (15, 12)
    assert df["generation"].max() == 4
    best = run.best(run=1)
    last = [r for r in rows if r["run"] == 1][-1]
    assert best.fitness == last["best"] and best.generation == 4
    # the recorded fitness is what the controller scores again
    assert best.evaluate() == best.fitness
    assert isinstance(best.evaluate("room3"), float)
    assert best.karva and best.expression
    assert run.best(run=1, generation=2).generation == 2


def test_a_replay_is_numpy_arrays():
    run = gepbot.evolve(SMOKE, out=Path(os.environ["GEPBOT_PY_TMP"]) / "r.mcap", force=True)
    ep = run.best().replay()
    n = len(ep["time"])
    assert n > 1
    assert ep["position"].shape == (n, 2) and ep["heading"].shape == (n,)
    assert ep["gene"].dtype.kind == "u"
    assert ep["fitness"] == run.best().fitness
    assert np.all(np.diff(ep["time"]) > 0)
    # each step's move, by name: the grid's four moves (or none)
    assert ep["action"].shape == (n, 2) and ep["action"][0, 0] == -1
    names = ep["action_names"]
    moves = {names[a] for a in ep["action"][1:, 0] if a >= 0}
    assert moves and moves <= {"MF", "MB", "MR", "ML"}


def test_a_continuous_replay_has_eight_readings(tmp_path):
    run = gepbot.evolve(
        str(ROOT / "configs" / "wall-cont-mg.toml"), out=tmp_path / "w.mcap", runs=1, generations=2
    )
    ep = run.best().replay()
    assert ep["readings"].shape == (len(ep["time"]), 8)
    # the start pose has no reading yet (NaN); every step's readings lie in the sensors' range
    assert np.all(np.isnan(ep["readings"][0]))
    steps = ep["readings"][1:]
    assert np.all((steps >= 0) & (steps <= 1.5))


def test_a_coevolved_role_scores_and_replays_in_its_team(tmp_path):
    # beyond the study: role r of co-evolved team-run k is run 4k + r, scored with its partners
    run = gepbot.evolve(
        str(ROOT / "configs" / "team-forage-coevolved.toml"),
        out=tmp_path / "co.mcap",
        runs=1,
        generations=2,
        overrides={"evolution.population": 10},
    )
    assert run.runs() == [0, 1, 2, 3]
    best = run.best(run=2)
    assert best.evaluate() == best.fitness
    assert best.replay()["fitness"] == best.fitness


def test_a_config_as_a_dict_and_overrides(tmp_path):
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads(Path(SMOKE).read_text())
    a = gepbot.evolve(config, out=tmp_path / "d.mcap", generations=3)
    b = gepbot.evolve(SMOKE, out=tmp_path / "p.mcap", generations=3)
    assert a.generations(as_dicts=True) == b.generations(as_dicts=True)
    c = gepbot.evolve(SMOKE, out=tmp_path / "c.mcap", generations=3, overrides={"grid.heading": "compass"})
    assert c.config["grid"]["heading"] == "compass"


def test_a_killed_file_reads_back(tmp_path):
    whole = gepbot.evolve(SMOKE, out=tmp_path / "whole.mcap", generations=30)
    data = Path(whole.path).read_bytes()
    cut = tmp_path / "cut.partial.mcap"
    cut.write_bytes(data[: len(data) // 2])
    f = gepbot.open(cut)
    assert f.truncated
    rows = f.generations(as_dicts=True)
    assert 0 < len(rows) < len(whole.generations(as_dicts=True))


def test_errors_are_value_errors_with_the_clis_message(tmp_path):
    with pytest.raises(ValueError, match="no-such.toml"):
        gepbot.evolve(str(tmp_path / "no-such.toml"), out=tmp_path / "x.mcap")
    with pytest.raises(ValueError, match="missing.mcap"):
        gepbot.open(tmp_path / "missing.mcap")
    with pytest.raises(ValueError, match="grid.heading"):
        gepbot.evolve(SMOKE, out=tmp_path / "y.mcap", overrides={"grid.heading": "sideways"})
    foreign = tmp_path / "foreign.mcap"
    foreign.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match="foreign.mcap"):
        gepbot.open(foreign)
    # a result is never replaced without force
    gepbot.evolve(SMOKE, out=tmp_path / "kept.mcap", generations=2)
    with pytest.raises(ValueError, match="--force|force"):
        gepbot.evolve(SMOKE, out=tmp_path / "kept.mcap", generations=2)
    with pytest.raises(ValueError, match="world"):
        gepbot.open(tmp_path / "kept.mcap").best().evaluate("no-such-world")


def test_worlds_lists_the_built_in_worlds():
    names = {w["name"]: w for w in gepbot.worlds()}
    assert {"room1", "room5", "test1", "test2", "wall2"} <= set(names)
    assert names["room2"]["kind"] == "grid" and names["room2"]["wall_adjacent_cells"] == 64


def test_report_and_compare(tmp_path):
    a = gepbot.evolve(SMOKE, out=tmp_path / "a.mcap", generations=6, runs=4)
    b = gepbot.evolve(SMOKE, out=tmp_path / "b.mcap", generations=6, runs=4, seed=99)
    r = gepbot.report([a.path], compare=[b.path])
    assert len(r["experiments"]) == 2
    assert r["experiments"][0]["runs"] == 4
    assert r["comparison"]["mann_whitney"] is None or "z" in r["comparison"]["mann_whitney"]
    cli = subprocess.run(
        [GEPBOT, "report", str(a.path), "--json"], check=True, capture_output=True, text=True
    )
    import json

    assert json.loads(cli.stdout)["experiments"][0]["success_rate"] == r["experiments"][0]["success_rate"]


def test_a_small_study_writes_its_report_and_returns_its_results(tmp_path):
    results = gepbot.study(tmp_path / "study", scale=0.02, only=["mutation-effect"], configs=ROOT / "configs")
    text = (tmp_path / "study" / "REPORT.md").read_text()
    assert "## The study's claims at a glance" in text and "mutation-effect" in text
    # the same data as the report: the claim's verdict and the mutation table's numbers
    assert [e["id"] for e in results["experiments"]] == ["mutation-effect"]
    claim = next(c for c in results["claims"] if c["id"] == "mutation-effect")
    assert claim["verdict"] in ("holds", "partly", "does-not-hold")
    rows = results["experiments"][0]["mutation"]
    assert len(rows) == 4 and all(0 <= r["neutral"] <= 1 for r in rows)
    # over the run files already there, only the report: the same results
    again = gepbot.study(tmp_path / "study", scale=0.02, only=["mutation-effect"], configs=ROOT / "configs", report_only=True)
    assert again == results


def test_symbolic_regression_fits_koza_s_quartic_and_is_deterministic():
    rng = np.random.default_rng(2001)
    x = rng.uniform(-1, 1, size=(50, 1))
    y = x[:, 0] ** 4 + x[:, 0] ** 3 + x[:, 0] ** 2 + x[:, 0]
    fits = [
        gepbot.Regressor(head=7, genes=3, population=200, generations=300, random_state=5).fit(x, y)
        for _ in range(2)
    ]
    a, b = fits
    assert a.expression == b.expression and a.fitness == b.fitness
    pred = a.predict(x)
    assert pred.shape == (50,)
    rmse = float(np.sqrt(np.mean((pred - y) ** 2)))
    assert abs(a.fitness - 1000 / (1 + rmse)) < 1e-6
    # far better than the best constant (the mean)
    assert rmse < 0.1 * float(np.std(y)), a.expression
    assert "x" in a.expression


def test_regression_with_constants_homeotic_genes_and_several_variables():
    rng = np.random.default_rng(3)
    x = rng.uniform(-2, 2, size=(80, 2))
    y = 3.5 * x[:, 0] - x[:, 1]
    r = gepbot.Regressor(functions="+ - *", constants=10, population=150, generations=200, random_state=2).fit(x, y)
    assert "x0" in r.expression or "x1" in r.expression
    assert r.predict(x).shape == (80,)
    h = gepbot.Regressor(functions="+ - * sin", homeotic=1, genes=2, generations=20, random_state=1).fit(x, y)
    assert np.isfinite(h.predict(x)).all()
    with pytest.raises(ValueError, match="named set"):
        gepbot.Regressor(functions="+ tanh").fit(x, y)
    with pytest.raises(ValueError, match="inconsistent numbers of samples"):
        gepbot.Regressor().fit(x, y[:10])
    from sklearn.exceptions import NotFittedError

    with pytest.raises(NotFittedError, match="fit"):
        gepbot.Regressor().predict(x)


def test_an_engine_with_a_python_fitness_function():
    xs = np.linspace(-1, 1, 21).reshape(-1, 1)
    want = xs[:, 0] ** 2 + xs[:, 0]
    calls = []

    def fitness(program):
        calls.append(1)
        err = np.abs(program(xs) - want).sum()
        return 1000.0 / (1.0 + err)

    best = gepbot.evolve_program(fitness, population=50, generations=40, seed=3, target=1000.0)
    again = gepbot.evolve_program(fitness, population=50, generations=40, seed=3, target=1000.0)
    assert best.expression == again.expression
    assert len(calls) >= 50
    assert np.abs(best(xs) - want).sum() < np.abs(want - want.mean()).sum()

    def broken(program):
        raise KeyError("no such thing")

    with pytest.raises(KeyError, match="no such thing"):
        gepbot.evolve_program(broken, population=10, generations=2)


def test_a_callback_sees_every_generation(tmp_path):
    seen = []
    run = gepbot.evolve(SMOKE, out=tmp_path / "cb.mcap", generations=6, runs=3, threads=2, callback=seen.append)
    assert sorted((s["run"], s["generation"]) for s in seen) == [(r, g) for r in range(3) for g in range(6)]
    rows = {(r["run"], r["generation"]): r["best"] for r in run.generations(as_dicts=True)}
    assert all(rows[(s["run"], s["generation"])] == s["best"] for s in seen)

    def broken(stats):
        raise RuntimeError("callback failed")

    with pytest.raises(RuntimeError, match="callback failed"):
        gepbot.evolve(SMOKE, out=tmp_path / "cb2.mcap", generations=2, callback=broken)


def test_ctrl_c_stops_the_run_and_keeps_its_file(tmp_path):
    import signal
    import threading

    out = tmp_path / "stopped.mcap"
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        gepbot.evolve(SMOKE, out=out, generations=100000, runs=1)
    timer.cancel()
    partial = tmp_path / "stopped.partial.mcap"
    kept = partial if partial.exists() else out
    rows = gepbot.open(kept).generations(as_dicts=True)
    assert len(rows) > 0
    # the next run is not stopped by the earlier request
    again = gepbot.evolve(SMOKE, out=tmp_path / "again.mcap", generations=3)
    assert len(again.generations(as_dicts=True)) == 6
    # between calls Ctrl-C is the interpreter's own: twice in a row, two KeyboardInterrupts
    # (not the end of the process that a second signal of a run means)
    import time

    for _ in range(2):
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(2)
