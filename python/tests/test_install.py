"""The shipped configs inside the package (issue 42, item 6): gepbot.configs() lists the
workspace's configs/, and a config runs by name from outside the source tree."""

from pathlib import Path

import gepbot

ROOT = Path(__file__).resolve().parents[2]


def test_configs_are_the_workspaces(tmp_path):
    shipped = gepbot.configs()
    folder = {p.stem: p.read_text() for p in (ROOT / "configs").glob("*.toml")}
    assert shipped == folder


def test_a_shipped_config_runs_by_name_outside_the_tree(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    run = gepbot.evolve("smoke", generations=2)
    assert Path(run.path).resolve() == (tmp_path / "runs" / "smoke.mcap").resolve()
    assert run.complete and run.config["name"] == "smoke"
    # the shipped sample table is there too
    sampled = gepbot.evolve("khepera-sampled", out=tmp_path / "k.mcap", generations=1, runs=1,
                            overrides={"evolution.population": 4})
    assert sampled.complete
    # a name that is no shipped config is a missing file, as before
    try:
        gepbot.evolve("no-such-config", out=tmp_path / "n.mcap")
    except ValueError as e:
        assert "no-such-config" in str(e)
    else:
        raise AssertionError("no error")
