"""Start-up: the package and the command line import only what a command needs.

``mountopt/__init__`` resolves its public names on first use (PEP 562), so ``mountopt --help``
and ``--version`` load neither numpy nor scipy, while every name of DESIGN §8's library API is
still importable from ``mountopt``; the CLI pins one BLAS thread unless the user set a count.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import mountopt
from mountopt.cli import threads

ROOT = Path(__file__).resolve().parents[2]
HEAVY = ("numpy", "scipy", "pandas", "pyarrow", "numba", "pydantic", "casadi", "matplotlib")

#: DESIGN §8 "Library API (all exported from mountopt)", plus what the package docstring maps.
LIBRARY_API = (
    "load_problem",
    "Problem",
    "analyze",
    "AnalysisResult",
    "solve",
    "SolveResult",
    "sweep",
    "pareto_front",
    "tolerance_study",
    "load_catalog",
    "shipped_catalogs",
    "Catalog",
    "InputError",
)


def _loaded_after(code: str, env: dict | None = None) -> set[str]:
    """Top-level packages of HEAVY imported by a fresh interpreter running ``code``."""
    probe = f"{code}\nimport sys\nprint(sorted({{m.split('.')[0] for m in sys.modules}}))"
    done = subprocess.run(
        [sys.executable, "-c", probe],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})},
    )
    loaded = eval(done.stdout.strip().splitlines()[-1])  # a list literal printed above
    return set(loaded) & set(HEAVY)


def test_every_library_name_is_exported_and_resolves():
    assert set(LIBRARY_API) <= set(mountopt.__all__)
    for name in mountopt.__all__:
        assert getattr(mountopt, name) is not None, name
    assert callable(mountopt.sweep) and callable(mountopt.analyze)
    namespace: dict = {}
    exec("from mountopt import *", namespace)
    assert set(mountopt.__all__) <= set(namespace)


def test_sweep_is_the_function_even_after_its_subpackage_is_imported():
    """``mountopt.sweep`` names both a subpackage and the public function; importing the
    subpackage first (as the CLI does) must not replace the function."""
    code = (
        "import mountopt.sweep.table, mountopt\n"
        "assert callable(mountopt.sweep) and mountopt.sweep.__name__ == 'sweep', mountopt.sweep\n"
        "from mountopt import sweep\n"
        "assert callable(sweep)"
    )
    _loaded_after(code)


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nonsense'"):
        _ = mountopt.nonsense


def test_import_and_help_load_no_numerical_library():
    assert _loaded_after("import mountopt") == set()
    help_run = (
        "import sys\nsys.argv = ['mountopt', '--help']\nfrom mountopt.cli import app\n"
        "try:\n    app()\nexcept SystemExit:\n    pass"
    )
    assert _loaded_after(help_run) == set()
    version_run = help_run.replace("'--help'", "'--version'")
    assert _loaded_after(version_run) == set()


def test_a_command_loads_what_it_needs():
    """Guards the test above against passing vacuously: loading a problem does load them."""
    code = f"import mountopt\nmountopt.load_problem({str(ROOT / 'problems' / 'lathe.toml')!r})"
    assert {"numpy", "pydantic"} <= _loaded_after(code)


def test_blas_threads_pinned_only_where_unset_and_before_numpy(monkeypatch):
    for name in threads.BLAS_THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setitem(sys.modules, "numpy", None)  # pretend numpy is loaded …
    assert threads.pin_blas_threads() is False  # … then the environment is left alone
    assert all(name not in os.environ for name in threads.BLAS_THREAD_VARIABLES)
    monkeypatch.delitem(sys.modules, "numpy")
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")  # the user's choice is kept
    assert threads.pin_blas_threads() is True
    assert os.environ["OPENBLAS_NUM_THREADS"] == "2"
    assert os.environ["MKL_NUM_THREADS"] == "1"


def test_the_command_line_runs_with_one_blas_thread():
    code = (
        "import sys\nsys.argv = ['mountopt', 'catalog', 'list', '--json']\n"
        "from mountopt.cli import app\n"
        "try:\n    app()\nexcept SystemExit:\n    pass\n"
        "from threadpoolctl import threadpool_info\n"
        "import numpy\n"
        "print(sorted({i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas'}))"
    )
    env = {k: v for k, v in os.environ.items() if k not in threads.BLAS_THREAD_VARIABLES}
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        env={**env, "PYTHONPATH": str(ROOT)},
    )
    assert done.stdout.strip().splitlines()[-1] == "[1]"
