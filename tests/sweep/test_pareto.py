"""Pareto fronts: non-dominated and complete (against a brute-force dominance filter)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import mountopt
from mountopt.sweep import nondominated, pareto_front
from mountopt.sweep.pareto import ParetoFront

from ..optimize.small_problems import box_problem

LATHE_SELECT = Path(__file__).parents[2] / "problems" / "lathe-select.toml"


RTOL = 1e-9


def brute_force(values: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    """Row i is kept when no row j is no worse in every objective and better in one.

    Written independently of :mod:`mountopt.sweep.pareto`, one row against all others:
    a and b are tied when |a − b| <= rtol·max(|a|, |b|).
    """
    keep = np.ones(len(values), dtype=bool)
    for i, a in enumerate(values):
        tied = np.abs(values - a) <= rtol * np.maximum(np.abs(values), np.abs(a))
        no_worse = np.all((values <= a) | tied, axis=1)
        better = np.any((values < a) & ~tied, axis=1)
        keep[i] = not np.any(no_worse & better)
    return keep


@pytest.mark.parametrize("k", [1, 2, 3])
def test_nondominated_equals_brute_force(k):
    rng = np.random.default_rng(k)
    values = rng.integers(0, 12, size=(400, k)).astype(float)  # many ties and duplicates
    np.testing.assert_array_equal(nondominated(values), brute_force(values))
    smooth = rng.standard_normal((300, k))
    np.testing.assert_array_equal(nondominated(smooth), brute_force(smooth))


def _near_ties(rng: np.random.Generator, n: int, k: int) -> np.ndarray:
    """Values on a coarse grid (signs mixed, zeros) moved by 0 to 3 tolerances.

    Chains of values each tied with the next but not with the last one make dominance with
    ties intransitive: the case a front-so-far filter gets wrong.
    """
    base = rng.integers(-3, 4, size=(n, k)).astype(float) * rng.choice([1e-3, 1.0, 1e6])
    steps = rng.integers(0, 4, size=(n, k)) * rng.choice([0.6, 0.9, 1.1]) * RTOL
    return base * (1.0 + steps) + np.where(base == 0.0, steps * 1e-300, 0.0)


def test_nondominated_with_near_ties_equals_brute_force_on_random_instances():
    """2000 random instances, 2-40 rows of 1-4 objectives, values tied within 1e-9."""
    rng = np.random.default_rng(2026)
    kept_dominated = 0
    for _ in range(2000):
        n, k = int(rng.integers(2, 41)), int(rng.integers(1, 5))
        values = _near_ties(rng, n, k)
        expected = brute_force(values)
        got = nondominated(values)
        np.testing.assert_array_equal(got, expected, err_msg=repr(values))
        # the exact (tie-free) filter would keep some of these: the tolerance is exercised
        kept_dominated += int(np.sum(brute_force(values, 0.0) & ~expected))
    assert kept_dominated > 100


def test_streamed_front_with_near_ties_equals_brute_force():
    rng = np.random.default_rng(11)
    for _ in range(100):
        values = _near_ties(rng, int(rng.integers(5, 60)), 2)
        frame = pd.DataFrame(values, columns=["a", "b"])
        frame["design"] = np.arange(len(frame))
        frame["feasible"] = True
        acc = ParetoFront(["a", "b"])
        for start in range(0, len(frame), 7):  # pieces smaller than a tie chain
            acc.add(frame.iloc[start : start + 7])
        expected = set(frame["design"][brute_force(values)])
        assert set(acc.front["design"]) == expected


def test_non_finite_values_are_refused():
    with pytest.raises(ValueError, match="finite"):
        nondominated(np.array([[1.0, np.nan], [0.0, 1.0]]))


def test_streamed_front_equals_the_front_of_the_whole():
    rng = np.random.default_rng(7)
    frame = pd.DataFrame(rng.random((2000, 3)), columns=["a", "b", "c"])
    frame["design"] = np.arange(len(frame))
    frame["feasible"] = rng.random(len(frame)) < 0.7
    acc = ParetoFront(["a", "b", "c"])
    for start in range(0, len(frame), 333):
        acc.add(frame.iloc[start : start + 333])
    whole = pareto_front(frame, "a,b,c")
    pd.testing.assert_frame_equal(acc.front, whole)
    feasible = frame[frame["feasible"]]
    expected = feasible[brute_force(feasible[["a", "b", "c"]].to_numpy())]
    assert sorted(whole["design"]) == sorted(expected["design"])


def test_sweep_writes_the_front_alongside(tmp_path):
    problem = box_problem()
    data = problem.model_dump()
    data["design"].update({"point": [0.5, 0.9, 0.2], "point_body": "box"})
    from mountopt.model.loading import load_problem_dict

    from ..optimize.small_problems import catalog

    problem = load_problem_dict(data, catalog=catalog())
    out = tmp_path / "box.csv"
    table = mountopt.sweep(problem, out=out, pareto="transmissibility,displacement,cost")
    front = pd.read_csv(tmp_path / "box.pareto.csv")
    feasible = table[table["feasible"]]
    values = feasible[["transmissibility", "displacement_m", "cost"]].to_numpy(float)
    expected = set(feasible["design"][brute_force(values)])
    assert set(front["design"]) == expected and len(front) == len(expected)
    assert front["feasible"].all()


def test_lathe_front_keeps_no_dominated_row():
    """The mirror-paired lathe: designs tied in transmissibility to round-off.

    Before ties were counted, the front of (transmissibility, deflection_max_m) kept three
    rows that a design with the same transmissibility (to 1e-15) and a smaller deflection
    dominates.
    """
    table = mountopt.sweep(mountopt.load_problem(LATHE_SELECT))
    front = mountopt.pareto_front(table, ["transmissibility", "deflection_max_m"])
    feasible = table[table["feasible"]]
    values = feasible[["transmissibility", "deflection_max_m"]].to_numpy(float)
    expected = set(feasible["design"][brute_force(values)])
    assert set(front["design"]) == expected
    assert len(expected) < len(feasible["design"][brute_force(values, 0.0)])


def test_unknown_objective_names_the_option():
    with pytest.raises(mountopt.InputError, match=r"--pareto.*displacement"):
        mountopt.sweep(box_problem(), pareto="transmissibility,displacement")
