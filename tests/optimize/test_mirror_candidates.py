"""Mirrored mounts are compared by the candidate values the search reads, not by the types
written on them (``optimize/symmetry._candidates_map``).

Until this change a reflection was refused when the *written* types of two mirrored mounts
had different loss factors or tables, although the search never reads a written type (it
takes every value from the candidates: ``test_mut_mirror_loss_factor.py``), while two
candidate lists of the same names were trusted to hold the same values. Now:

- a written type on one side of a plane keeps the mirror, and the optimum still equals the
  kernel's enumeration of every design (``reference.py``, no search code);
- a difference in any value of one candidate of one mount (stiffness, damping, loss factor,
  dynamic ratio, load rating, price, force curve, frequency table), however small, refuses
  every reflection that moves that mount: a property test over 2,000 random perturbations,
  decided by the data checks alone (``samples=0``), with the unperturbed control keeping all.
"""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest

from mountopt.dynamics.frequency_dependent import PropertyTable
from mountopt.dynamics.nonlinear import ForceDeflectionCurve
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import MIRROR_TOLERANCE, group_symmetries, mirror_mismatch

from .reference import optimal_designs
from .small_problems import TYPES, medium_table_entry, symmetric_data

#: z mirror, x mirror, half turn of the four corner mounts M1 (+,+), M2 (+,−), M3 (−,+), M4 (−,−).
MIRRORS = [[1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]]
ETA = {"soft": 0.1, "medium": 0.2}  # distinct: a written type changes the model ("hard" is viscous)


def _catalog() -> Catalog:
    """The small-problem types, soft and medium with loss factors and hard viscous, medium
    with a force curve, and one more with a frequency table: every candidate field is set."""
    entries = [
        {"name": n, "stiffness": k, "load_range": r, "price": p, "source": "test"}
        | ({"loss_factor": [ETA[n]] * 3} if n in ETA else {"damping": b})
        for n, (k, b, r, p) in TYPES.items()
    ]
    k = TYPES["medium"][0]
    entries[1]["force_deflection"] = [[0.0, 0.0], [0.01, 0.011 * k[1]], [0.05, 0.06 * k[1]]]
    entries[1]["dynamic_ratio"] = 1.2
    entries.append(medium_table_entry())
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def _problem(written: tuple[str, ...] = (), candidates=("soft", "medium", "hard"), scale=None):
    data = symmetric_data()
    if scale is not None:
        data["mounts"][0]["stiffness_scale"] = scale
    for mount, name in zip(data["mounts"], written, strict=False):
        mount["type"] = name
    for mount in data["mounts"]:
        mount["types"] = list(candidates)
    return load_problem_dict(copy.deepcopy(data), catalog=_catalog())


def _found(evaluator, samples: int = 8) -> list[list[int]]:
    return sorted(p.tolist() for p in group_symmetries(evaluator.space, evaluator, samples))


@pytest.mark.parametrize(
    "written", [("medium",), ("hard", "soft"), ("soft", "soft", "hard", "medium")]
)
def test_written_types_that_differ_across_the_planes_keep_every_mirror(written):
    problem = _problem(written)
    evaluator = LayoutEvaluator(design_space(problem))
    etas = {e.loss_factor[0] for e in evaluator.model.elements if e.is_mount}
    assert len(etas) > 1  # the written types do differ across a plane (the old refusal)
    assert _found(evaluator) == MIRRORS
    # Soundness: every kept mirror maps every one of the 81 designs onto an equal one.
    designs = np.array(list(itertools.product(range(3), repeat=4)))
    for perm in group_symmetries(evaluator.space, evaluator):
        assert mirror_mismatch(evaluator, designs, perm) <= MIRROR_TOLERANCE


def test_with_a_written_type_on_one_side_the_mirrored_search_equals_enumeration():
    problem = _problem(("hard", "soft", "soft", "medium"))
    value, designs = optimal_designs(problem)
    result = solve(problem)
    assert result.status == "optimal"
    assert result.search["mirror_images_skipped"] > 0  # the mirrors were used
    # 1e-9: the engine's and the kernel's sums of the same response, per speed.
    assert result.objective == pytest.approx(value, rel=1e-9)
    assert {m.name: m.type for m in result.mounts} in designs


@pytest.mark.parametrize("scale", [float(np.nextafter(1.0, 2.0)), 1.001, 0.5])
def test_a_stiffness_scale_on_one_mount_refuses_every_mirror_by_the_data_alone(scale):
    # The same candidate names on every mount, but M1's candidates are scaled: before this
    # change only the sampled guard could refuse the mirrors (names were all that was
    # compared); now the data checks do, for any factor other than 1.
    plain = LayoutEvaluator(design_space(_problem()))
    assert _found(plain, samples=0) == MIRRORS
    scaled = LayoutEvaluator(design_space(_problem(scale=scale)))
    names = {tuple(c.name for c in m.candidates) for m in scaled.space.mounts}
    assert len(names) == 1  # the names agree: only the values differ
    assert _found(scaled, samples=0) == []


#: Candidate arrays of ``CandidateTables``, each (m, T, ...).
ARRAYS = ("k", "b", "eta", "dynamic_ratio", "load_range", "price")


def _changed(value: float, rng) -> float:
    """A different value: a relative change from 1 ulp to 10 %, or a finite one for 0, ±inf, nan."""
    if not np.isfinite(value) or value == 0.0:
        return float(rng.uniform(0.5, 2.0))
    if rng.random() < 0.2:
        return float(np.nextafter(value, np.inf))
    return float(value * (1.0 + 10.0 ** rng.uniform(-15, -1)))


def _perturb(tables, rng) -> tuple[int, str]:
    """Change one value of one candidate of one mount in place; return (mount, what)."""
    s = int(rng.integers(tables.k.shape[0]))
    t = int(rng.integers(tables.k.shape[1]))
    kind = rng.choice([*ARRAYS, "curve", "table"])
    if kind in ARRAYS:
        array = getattr(tables, kind)  # (m, T) or (m, T, axes)
        index = (s, t) if array.ndim == 2 else (s, t, int(rng.integers(array.shape[2])))
        array[index] = _changed(float(array[index]), rng)
        return s, str(kind)
    store = tables.curves if kind == "curve" else tables.tables
    key = next((k for k in store if k[0] == s), None)
    if key is None or rng.random() < 0.2:  # a curve or table on one side only
        key = key or (s, t)
        if key in store:
            del store[key]
        else:
            store[key] = next(iter(store.values()))
        return s, f"{kind} on one side"
    if kind == "curve":
        d, f = store[key].deflection.copy(), store[key].force_points.copy()
        f[-1] = _changed(float(f[-1]), rng)
        store[key] = ForceDeflectionCurve(d, f)
    else:
        old = store[key]
        stiffness = old.stiffness.copy()
        axis = int(rng.integers(3))
        stiffness[-1, axis] = _changed(float(stiffness[-1, axis]), rng)
        store[key] = PropertyTable(old.frequency_hz, stiffness, old.loss_factor, old.damping)
    return s, kind


def test_any_difference_in_one_candidates_values_refuses_the_mirrors_moving_that_mount():
    problem = _problem(candidates=("soft", "medium", "hard", "medium-table"))
    evaluator = LayoutEvaluator(design_space(problem))
    tables = evaluator.candidates
    assert tables.curves and tables.tables  # every field kind is present
    assert _found(evaluator, samples=0) == MIRRORS  # the control: equal values keep all
    pristine = {name: getattr(tables, name).copy() for name in ARRAYS}
    curves, frequency_tables = dict(tables.curves), dict(tables.tables)
    rng = np.random.default_rng(20261224)
    for trial in range(2000):
        mount, what = _perturb(tables, rng)
        # Every mirror of the corner layout moves every mount: none may survive.
        assert _found(evaluator, samples=0) == [], (trial, mount, what)
        for name, array in pristine.items():
            getattr(tables, name)[...] = array
        tables.curves.clear()
        tables.curves.update(curves)
        tables.tables.clear()
        tables.tables.update(frequency_tables)
    assert _found(evaluator, samples=0) == MIRRORS  # restored: the checks were not stuck
