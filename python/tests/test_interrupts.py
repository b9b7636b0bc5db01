"""Ctrl-C in Regressor.fit and evolve_program, evolve(resume=...), and messages in Python
terms (issue 42, item 4)."""

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import gepbot

ROOT = Path(__file__).resolve().parents[2]
SMOKE = str(ROOT / "configs" / "smoke.toml")


@pytest.fixture(autouse=True)
def fixed_clock(monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")


def interrupt_after(seconds):
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_in_fit_keeps_the_best_so_far_within_a_generation(monkeypatch):
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, size=(20000, 3))
    y = x[:, 0] ** 3 + x[:, 1] * x[:, 2]
    ends = []  # when each generation ended (verbose=2 prints a line per generation)

    class Clock:
        def write(self, text):
            if text.startswith("generation"):
                ends.append(time.monotonic())

        def flush(self):
            pass

    monkeypatch.setattr("sys.stdout", Clock())
    sent = []

    def interrupt():
        while len(ends) < 3:
            time.sleep(0.005)
        # halfway through the fourth generation
        time.sleep(0.5 * (ends[2] - ends[1]))
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    # mutation 0.5: nearly every offspring is new, so each generation is evaluated in full
    r = gepbot.Regressor(population=1500, generations=10**6, mutation=0.5, stop=False, random_state=1, verbose=2)
    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt, match="best program so far is kept"):
        r.fit(x, y)
    stopped = time.monotonic()
    generation = min(b - a for a, b in zip(ends[1:], ends[2:]))
    # raised within the generation in flight, not at its end
    assert stopped - sent[0] < 0.3 * generation, (stopped - sent[0], generation)
    assert r.generations_run == len(ends) and r.predict(x[:5]).shape == (5,) and r.expression
    # the next fit is not stopped by the earlier request
    assert gepbot.Regressor(generations=3, random_state=1).fit(x[:50], y[:50]).generations_run <= 3


def test_ctrl_c_in_evolve_program_raises_with_the_best_program():
    xs = np.linspace(-1, 1, 21).reshape(-1, 1)
    calls = []

    def fitness(program):
        calls.append(1)
        if len(calls) == 250:
            os.kill(os.getpid(), signal.SIGINT)
        if len(calls) > 200:
            time.sleep(0.05)  # each generation after the second takes seconds
        return 1000.0 / (1.0 + np.abs(program(xs) - xs[:, 0] ** 2).sum())

    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt) as stop:
        gepbot.evolve_program(fitness, population=100, generations=1000, seed=3)
    assert time.monotonic() - started < 4.0, "the generation in flight (100 × 50 ms) was not finished"
    assert len(calls) < 300
    best = stop.value.program
    assert best is not None and best(xs).shape == (21,)


def test_a_stopped_evolve_reads_back_incomplete_and_resumes(tmp_path, capfd):
    out = tmp_path / "stopped.mcap"
    timer = interrupt_after(1.0)
    with pytest.raises(KeyboardInterrupt) as stop:
        gepbot.evolve(SMOKE, out=out, generations=100000, runs=1)
    timer.cancel()
    partial = tmp_path / "stopped.partial.mcap"
    message = str(stop.value)
    assert f"gepbot.evolve(resume={str(partial)!r}" in message.replace('"', "'"), message
    assert "--resume" not in message
    # nothing printed speaks the command line's words either
    assert "--resume" not in capfd.readouterr().err
    f = gepbot.open(partial)
    assert not f.complete
    done = len(f.generations(as_dicts=True))
    assert done > 0
    whole = gepbot.evolve(resume=partial, generations=done + 3)
    assert Path(whole.path) == out and whole.complete
    assert len(whole.generations(as_dicts=True)) == done + 3
    assert gepbot.evolve(SMOKE, out=tmp_path / "d.mcap", generations=2).complete


def test_messages_speak_python(tmp_path):
    gepbot.evolve(SMOKE, out=tmp_path / "kept.mcap", generations=2)
    with pytest.raises(ValueError) as e:
        gepbot.evolve(SMOKE, out=tmp_path / "kept.mcap", generations=2)
    assert "force=True" in str(e.value) and "--force" not in str(e.value)
    tomllib = pytest.importorskip("tomllib")
    config = tomllib.loads(Path(SMOKE).read_text())
    config["evolution"]["populaton"] = 10
    with pytest.raises(ValueError) as e:
        gepbot.evolve(config, out=tmp_path / "typo.mcap")
    text = str(e.value)
    assert "populaton" in text and "the dict given" in text
    assert "gepbot-py-" not in text and ".toml" not in text
    with pytest.raises(ValueError) as e:
        gepbot.evolve(resume=tmp_path / "kept.mcap")
    assert "resume=" in str(e.value) and "--" not in str(e.value)
