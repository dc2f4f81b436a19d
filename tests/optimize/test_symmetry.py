"""Mirror symmetry in the type search: used only where every objective and constraint is
invariant, and then never changing the optimum (finding 1 of issue 12).

References: enumeration of all 81 designs by the kernel (``reference.py``, no search code),
and the evaluator's design-by-design outputs for designs and their mirror images.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import (
    MIRROR_TOLERANCE,
    group_symmetries,
    mirror_image,
    mirror_mismatch,
)

from .reference import best_design, optimal_designs
from .small_problems import load, symmetric_data


def _symmetries(data):
    problem = load(data)
    space = design_space(problem)
    return problem, group_symmetries(space, LayoutEvaluator(space))


def _point_off_plane():
    data = symmetric_data()
    # Today's main used both mirrors here and returned a design 9.9 % worse than the optimum.
    data["design"].update(objective="displacement", point=[-0.5, 0.9, -0.3], point_body="base")
    return data


def _travelling_wave():
    data = symmetric_data()
    data["floor_excitations"] = [
        {
            "name": "tram",
            "direction": [0.0, 1.0, 0.0],
            "displacement": 1e-5,
            "wave_speed": 40.0,
            "wave_direction": [-1.0, 0.0, 0.0],  # main: 3.1 % worse than the optimum
        }
    ]
    data["design"].update(objective="floor_motion", point=[0.0, 0.9, 0.0], point_body="base")
    return data


def _joint_damping():
    data = symmetric_data(two_bodies=True)
    data["joints"][0]["damping"] = [6000.0, 6000.0, 6000.0]
    return data


def _oblique_wave_bound():
    # Symmetric objective, asymmetric constraint: the floor-motion bound reads the wave.
    data = _travelling_wave()
    data["floor_excitations"][0]["wave_direction"] = [1.0, 0.0, 1.0]
    data["design"].update(objective="transmissibility")
    return data


def _tables_catalog():
    from mountopt.model import Catalog

    from .small_problems import TYPES, medium_table_entry

    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "price": p, "source": "test"}
        for n, (k, b, r, p) in TYPES.items()
    ]
    entries.append(medium_table_entry())
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def _table_on_one_side():
    # Two fixed mounts on the plane x = 0 at z = ±0.4: one with a frequency table. The x
    # mirror maps each onto itself (kept), the z mirror swaps them (dropped).
    data = symmetric_data()
    data["mounts"] += [
        {"name": "F1", "body": "base", "at": [0.0, 0.0, 0.4], "type": "medium"},
        {"name": "F2", "body": "base", "at": [0.0, 0.0, -0.4], "type": "medium-table"},
    ]
    return data


def test_a_frequency_table_on_one_side_disables_that_mirror_only():
    from mountopt.model.loading import load_problem_dict

    problem = load_problem_dict(_table_on_one_side(), catalog=_tables_catalog())
    space = design_space(problem)
    perms = group_symmetries(space, LayoutEvaluator(space))
    assert len(perms) == 1
    value, design = best_design(problem)
    result = solve(problem)
    assert result.status == "optimal"
    # 1e-9: the engine's table interpolation and the kernel's, per speed.
    assert result.objective == pytest.approx(value, rel=1e-9)
    assert {m.name: m.type for m in result.mounts} == design


BROKEN = {
    "design point off the mirror planes": (_point_off_plane, 0),
    "floor wave along x": (_travelling_wave, 1),  # the z mirror still holds
    "joint damping on one side": (_joint_damping, 1),  # the joints lie on z = 0
}


@pytest.mark.parametrize("case", list(BROKEN))
def test_asymmetric_data_disables_the_mirror_and_the_optimum_equals_enumeration(case):
    make, kept = BROKEN[case]
    data = make()
    problem, perms = _symmetries(data)
    assert len(perms) == kept, case
    value, designs = optimal_designs(problem)
    result = solve(problem)
    assert designs and result.status == "optimal"
    # 1e-9: the evaluator and the kernel solve the same systems by different factorisations.
    assert result.objective == pytest.approx(value, rel=1e-9)
    # A kept mirror makes mirror-image designs tie to an ulp: any of the tied optima is right.
    assert {m.name: m.type for m in result.mounts} in designs


def test_symmetric_machines_keep_their_mirrors_and_the_optimum():
    for data in (symmetric_data(), symmetric_data(two_bodies=True)):
        problem, perms = _symmetries(data)
        assert len(perms) == 3  # two mirrors and the half turn
        value, _ = best_design(problem)
        result = solve(problem)
        assert result.search["mirror_images_skipped"] > 0
        assert result.objective == pytest.approx(value, rel=1e-9)


def test_an_asymmetric_constraint_disables_the_mirror_for_a_symmetric_objective():
    _, perms = _symmetries(_oblique_wave_bound())
    assert perms == []


def _random_machine(rng):
    """A symmetric machine, then one of its data broken (or not) at random."""
    data = symmetric_data(two_bodies=bool(rng.integers(2)))
    breaks = rng.integers(0, 6)
    if breaks == 1:
        data["design"].update(
            objective="displacement",
            point=[float(rng.choice([0.0, 0.4])), 0.9, float(rng.choice([0.0, 0.3]))],
            point_body="base",
        )
    elif breaks == 2:
        data["excitations"][0]["at"] = [float(rng.choice([0.0, 0.2])), 1.2, 0.0]
    elif breaks == 3 and len(data["joints"]):
        data["joints"][0]["damping"] = [float(rng.uniform(100, 5000))] * 3
    elif breaks == 4:
        angle = float(rng.choice([0.0, 0.5, np.pi / 2]))
        data["floor_excitations"] = [
            {
                "name": "wave",
                "direction": [0.0, 1.0, 0.0],
                "displacement": 1e-5,
                "wave_speed": float(rng.uniform(20, 200)),
                "wave_direction": [np.cos(angle), 0.0, np.sin(angle)],
            }
        ]
        data["design"].update(point=[0.0, 0.9, 0.0], point_body="base")
    elif breaks == 5:
        data["mounts"][0]["at"] = [0.6 + float(rng.choice([0.0, 0.05])), 0.0, 0.4]
    return data


def test_every_kept_mirror_maps_every_design_onto_an_equal_one():
    # Property: for random symmetric machines with one datum broken at random, every
    # permutation the search would use maps each of the 81 designs onto a design with equal
    # frequencies, loads, tilt, floor force, point and floor motion (to MIRROR_TOLERANCE).
    rng = np.random.default_rng(12)
    used = 0
    for _ in range(40):
        data = _random_machine(rng)
        problem = load(copy.deepcopy(data))
        space = design_space(problem)
        evaluator = LayoutEvaluator(space)
        choices = np.array(np.meshgrid(*[range(3)] * 4, indexing="ij")).reshape(4, -1).T
        for perm in group_symmetries(space, evaluator):
            used += 1
            assert mirror_mismatch(evaluator, choices, perm) <= MIRROR_TOLERANCE
            assert not np.array_equal(mirror_image(choices, perm), choices)
    assert used > 0
