"""The test order of mutmut's mutant runs (``tests/mutation/mutation_order.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mutation"))
from mutation_order import fastest_first


def test_files_run_by_their_fastest_test_and_tests_by_duration_with_unknown_ones_last():
    ids = ["a.py::slow", "b.py::x", "a.py::fast", "c.py::new", "b.py::y"]
    durations = {"a.py::slow": 9.0, "a.py::fast": 0.1, "b.py::x": 0.5, "b.py::y": 0.2}
    order = [ids[i] for i in fastest_first(ids, durations)]
    assert order == ["a.py::fast", "a.py::slow", "b.py::y", "b.py::x", "c.py::new"]


def test_the_order_is_a_permutation_keeping_each_file_contiguous():
    rng = np.random.default_rng(7)
    for _ in range(500):
        n = int(rng.integers(1, 40))
        ids = [f"f{rng.integers(0, 6)}.py::t{i}" for i in range(n)]
        durations = {t: float(rng.exponential()) for t in ids if rng.random() < 0.8}
        order = fastest_first(ids, durations)
        assert sorted(order) == list(range(n))
        files = [ids[i].split("::")[0] for i in order]
        seen = [f for j, f in enumerate(files) if j == 0 or f != files[j - 1]]
        assert len(seen) == len(set(seen))  # no file comes back after another one
        firsts = [min(durations.get(t, np.inf) for t in ids if t.startswith(f)) for f in seen]
        assert firsts == sorted(firsts)
