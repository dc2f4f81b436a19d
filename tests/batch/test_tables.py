"""Frequency tables in the search and the sweep (issue 14 item 5), and the bounds they use.

The selection problem: the 600 kg box, four mounts, each soft (a stiffening rubber table),
medium (constant) or hard (a table that dips in frequency), running speeds 20–40 Hz, so that
isolation binds and the verdict of some designs differs between the catalogue constants and
the tables. ``solve`` and ``sweep`` must agree with enumerating all 81 designs through
``analyze`` (each mode at its own frequency, direct solves with table values).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mountopt
from mountopt.batch import BatchEvaluator
from mountopt.optimize import design_space, solve

from .cases import box, random_designs, reference

SPEED = (20.0, 40.0)
ALL = np.array(list(itertools.product(range(3), repeat=4)))


@pytest.fixture(scope="module")
def tabled():
    return box("tables", point=False, speed=SPEED)


@pytest.fixture(scope="module")
def enumeration(tabled):
    """(isolated, feasible, T) of every design by analyze."""
    out = []
    for g in ALL:
        ref = reference(tabled, g)
        rated = all(
            m.load_range_n is None or m.load_range_n[0] <= m.static_load_n <= m.load_range_n[1]
            for m in ref.mounts
        )
        out.append((ref.isolation.ok, ref.isolation.ok and rated, ref.transmissibility))
    iso, feasible, t = (np.array(v) for v in zip(*out, strict=True))
    return iso, feasible, t


def test_the_tables_change_the_verdict_of_some_designs(tabled, enumeration):
    # Otherwise the tests below could not tell a search that ignores the tables.
    iso, feasible, _ = enumeration
    constant = box("linear", point=False, speed=SPEED)
    nominal = BatchEvaluator(design_space(constant)).screen(ALL).isolation_ok
    assert np.any(nominal != iso)
    assert 3 <= feasible.sum() < len(ALL)


def test_sweep_rows_equal_analyze_of_each_design(tabled, enumeration):
    iso, feasible, t = enumeration
    table = mountopt.sweep(tabled).sort_values("design")
    np.testing.assert_array_equal(table["isolation_ok"].to_numpy(), iso)
    np.testing.assert_array_equal(table["feasible"].to_numpy(), feasible)
    # exact methods on both sides (direct solves with the table values): 1e-8
    np.testing.assert_allclose(table["transmissibility"].to_numpy(), t, rtol=1e-8)


def test_solve_finds_the_optimum_of_enumeration_through_analyze(tabled, enumeration):
    _, feasible, t = enumeration
    best = int(np.flatnonzero(feasible)[np.argmin(t[feasible])])
    result = solve(tabled)
    assert result.status == "optimal"
    assert result.objective == pytest.approx(t[best], rel=1e-8)
    names = ("soft", "medium", "hard")
    assert {m.name: m.type for m in result.mounts} == {
        f"M{i + 1}": names[c] for i, c in enumerate(ALL[best])
    }


@pytest.mark.parametrize("kind", ["tables", "rising", "linear"])
def test_loewner_bounds_hold_for_random_designs_and_partial_assignments(kind):
    # For 3000 random (partial) assignments: every natural frequency of every completion
    # lies between the eigenvalues of the per-mount lower and upper stiffness bounds
    # (unassigned mounts: bounds over all their candidates). Non-monotone tables included.
    problem = box(kind, point=False)
    evaluator = BatchEvaluator(design_space(problem))
    lo, hi = evaluator.stiffness_bounds()
    rng = np.random.default_rng(7)
    designs = random_designs(problem, 3000, seed=8)
    fixed = rng.random(designs.shape) < 0.5  # which mounts a partial assignment fixes
    rows = np.arange(4)
    k_lo = np.where(fixed[..., None], lo[rows, designs], lo[:, :3].min(axis=1))
    k_hi = np.where(fixed[..., None], hi[rows, designs], hi[:, :3].max(axis=1))
    lam_lo = np.linalg.eigvalsh(evaluator.layout.stiffness(k_lo))
    lam_hi = np.linalg.eigvalsh(evaluator.layout.stiffness(k_hi))
    omega2 = (2 * np.pi * evaluator.screen(designs).frequency_hz) ** 2
    assert np.all(lam_lo <= omega2 * (1 + 1e-10))
    assert np.all(omega2 <= lam_hi * (1 + 1e-10))


def test_tolerance_corners_bound_frequencies_for_rising_tables_only():
    # exact_corners: proven for tables non-decreasing in frequency (docstring); a property
    # test on 2000 random designs and factor vectors in ±20 %.
    rising = BatchEvaluator(design_space(box("rising", point=False)))
    assert rising.exact_corners
    assert not BatchEvaluator(design_space(box("tables", point=False))).exact_corners
    rng = np.random.default_rng(11)
    designs = random_designs(box("rising"), 2000, seed=12)
    factors = rng.uniform(0.8, 1.2, size=designs.shape)
    f = rising.screen(designs, factors).frequency_hz
    soft = rising.screen(designs, np.full(designs.shape, 0.8)).frequency_hz
    stiff = rising.screen(designs, np.full(designs.shape, 1.2)).frequency_hz
    assert np.all(soft <= f * (1 + 1e-10)) and np.all(f <= stiff * (1 + 1e-10))


def test_robust_solve_with_non_monotone_tables_samples_isolation():
    evaluator = BatchEvaluator(design_space(box("tables", point=False, speed=SPEED)))
    feasible = evaluator.screen(ALL).feasible
    robust, check = evaluator.robust_screen(ALL, 0.1)
    # Every vertex of the 4-mount box (the two uniform corners among them), and isolation
    # only vertex-checked: a table that dips in frequency breaks the Loewner-order proof.
    assert check.vertices == 2**4 and check.exhaustive
    assert not check.isolation_exact and not check.proven
    assert "vertices" in check.describe()["isolation"]
    assert not np.any(robust.feasible & ~feasible)
    # The vertex flags are those of screening each design at each vertex.
    factors = 0.9 + 0.2 * np.array(list(itertools.product((0, 1), repeat=4)), dtype=float)
    at_vertices = np.stack(
        [evaluator.screen(ALL, np.tile(f, (len(ALL), 1))).feasible for f in factors]
    )
    np.testing.assert_array_equal(robust.feasible, feasible & at_vertices.all(axis=0))
