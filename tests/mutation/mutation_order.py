"""pytest plugin for mutmut's mutant runs: run the fastest tests first (loaded by ``mutate.py``).

mutmut runs a mutant's tests with ``-x``, so a killed mutant costs the tests run before the
first failing one. mutmut passes them in the order of a Python ``set`` (arbitrary), so a mutant
that one 0.05 s test kills may first run a 60 s study. This plugin sorts the collected tests of a
mutant run by the duration mutmut's stats pass measured (``mutants/mutmut-stats.json``,
``duration_by_test``), fastest first; unknown tests go last, in their given order. Tests of one
file stay together (the files ordered by their fastest test), so module-scoped fixtures are
built once.

It changes which test kills a mutant, never whether the mutant is killed: every selected test
still runs on a survivor, and the suite's tests are independent of their order (CI runs them
under pytest-xdist). It does nothing outside a mutant run (stats, clean and forced-fail runs keep
pytest's order, so the durations are measured as before).
"""

from __future__ import annotations

import json
import os
from pathlib import Path


def _durations() -> dict[str, float]:
    path = Path("mutmut-stats.json")  # mutmut runs the tests from inside mutants/
    if not path.exists():
        return {}
    try:
        return dict(json.loads(path.read_text()).get("duration_by_test", {}))
    except (OSError, ValueError):
        return {}


def fastest_first(nodeids: list[str], durations: dict[str, float]) -> list[int]:
    """The order (indices into ``nodeids``) that runs the fastest files and tests first.

    Parameters
    ----------
    nodeids : list of str
        pytest node ids, ``path::name[param]``.
    durations : dict
        Measured call duration of each node id, s. A missing id counts as infinitely slow.

    Returns
    -------
    list of int
        A permutation of ``range(len(nodeids))``: files by their fastest test, then the tests
        of each file by duration; ties keep the given order.
    """
    inf = float("inf")

    def cost(i: int) -> float:
        return durations.get(nodeids[i], inf)

    def file_of(i: int) -> str:
        return nodeids[i].split("::", 1)[0]

    best: dict[str, float] = {}
    for i in range(len(nodeids)):
        best[file_of(i)] = min(best.get(file_of(i), inf), cost(i))
    return sorted(range(len(nodeids)), key=lambda i: (best[file_of(i)], file_of(i), cost(i)))


def pytest_collection_modifyitems(session, config, items) -> None:
    if "__mutmut_" not in os.environ.get("MUTANT_UNDER_TEST", ""):
        return
    durations = _durations()
    if not durations:
        return
    order = fastest_first([item.nodeid for item in items], durations)
    items[:] = [items[i] for i in order]
