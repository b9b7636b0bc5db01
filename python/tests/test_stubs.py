"""The stubs agree with the runtime (mypy's stubtest), and every parameter is documented in
its docstring (issue 42, item 5)."""

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import gepbot

HERE = Path(__file__).resolve().parent


def test_the_stubs_match_the_runtime(tmp_path):
    pytest.importorskip("mypy")
    config = tmp_path / "mypy.ini"
    # the checked package's own imports (scikit-learn, sympy) ship no stubs
    config.write_text("[mypy]\nignore_missing_imports = True\nfollow_imports = silent\n")
    checked = subprocess.run(
        [
            sys.executable, "-m", "mypy.stubtest", "gepbot",
            "--mypy-config-file", str(config),
            "--allowlist", str(HERE / "stubtest-allowlist.txt"),
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert checked.returncode == 0, checked.stdout + checked.stderr


@pytest.mark.parametrize(
    "function", [gepbot.Regressor, gepbot.evolve, gepbot.evolve_program, gepbot.report, gepbot.study]
)
def test_every_parameter_is_documented(function):
    doc = inspect.getdoc(function) or ""
    for name in inspect.signature(function).parameters:
        assert f"{name} :" in doc or f"{name}:" in doc, f"{function.__name__}: {name} is not documented"


def test_help_explains_the_regressors_parameters():
    text = inspect.getdoc(gepbot.Regressor) or ""
    assert "random_state" in text and "n_jobs" in text and "optimize" in text
