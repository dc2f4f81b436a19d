"""Static equilibrium through `analyze` (DESIGN §5 `mounts[].static_force_n`).

Whatever the mounts, the floor carries the machine: the forces the mounts pass to the floor
sum to the weight, towards −vertical, and their moment about the centre of gravity (where the
weight acts) vanishes when the mounts have no rotational stiffness. On inclined mounts the
load axis is not vertical, so a transposed direction-cosine matrix or a lost shear force
breaks the sum (by 24 % at 30°); a flipped lever arm breaks the moment.
"""

from __future__ import annotations

import numpy as np
import pytest

import mountopt
from mountopt.model.loading import load_problem_dict

from .machines import COG, MASS, MOUNTS, machine, machine_dict

G = 9.80665  # m/s², the standard gravity the loader uses by default
WEIGHT = MASS * G
TOL = 1e-9  # relative; a linear 6×6 solve is accurate to ~1e-13 here


def _forces(result) -> np.ndarray:
    return np.array([m.static_force_n for m in result.mounts])


def test_floor_forces_on_inclined_mounts_sum_to_the_weight():
    forces = _forces(mountopt.analyze(machine()))
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, -WEIGHT, 0.0], atol=TOL * WEIGHT)
    # the inclined mounts carry shear: their forces are not vertical
    assert abs(forces[0, 0]) > 0.05 * abs(forces[0, 1])
    assert abs(forces[2, 2]) > 0.05 * abs(forces[2, 1])


def test_floor_forces_on_inclined_mounts_have_no_moment_about_the_cog():
    forces = _forces(mountopt.analyze(machine()))
    arms = np.array([at for _, at, *_ in MOUNTS]) - np.array(COG)
    np.testing.assert_allclose(np.cross(arms, forces).sum(axis=0), 0.0, atol=TOL * WEIGHT * 1.0)


def test_static_load_is_the_force_along_each_load_axis():
    result = mountopt.analyze(machine())
    for (_, _, axes, k), mount in zip(MOUNTS, result.mounts, strict=True):
        load_axis = np.eye(3)[1] if axes is None else np.array(axes[1])
        # the mount pushes the floor along −(load axis) with its static load
        assert -np.dot(mount.static_force_n, load_axis) == pytest.approx(
            mount.static_load_n, rel=1e-9
        )
        assert mount.static_deflection_m == pytest.approx(mount.static_load_n / k[1], rel=1e-9)
        assert mount.static_load_n > 0.0


def test_rotational_stiffness_of_the_mounts_keeps_the_force_sum():
    forces = _forces(mountopt.analyze(machine(rotational_stiffness=4.0e4)))
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, -WEIGHT, 0.0], atol=TOL * WEIGHT)


def test_three_vertical_mounts_share_the_weight_by_the_lever_rule():
    # statically determinate: with three vertical mounts at one height the vertical loads
    # follow from ΣF = W and ΣM = 0 alone, whatever the stiffnesses (horizontal forces at a
    # common height sum to zero and so add no moment). Hand calculation: the loads are W times
    # the barycentric coordinates of the centre of gravity in the mounts' triangle.
    points = np.array([[0.8, 0.0, 0.5], [0.6, 0.0, -0.55], [-0.7, 0.0, 0.1]])
    stiff = [(3.1e5, 9.0e5, 4.2e5), (1.2e5, 4.5e5, 2.3e5), (5.8e5, 1.6e6, 2.9e5)]
    mounts = tuple(
        (f"M{i}", tuple(p), None, k) for i, (p, k) in enumerate(zip(points, stiff, strict=True))
    )
    forces = _forces(mountopt.analyze(load_problem_dict(machine_dict(mounts=mounts))))
    x, z = points[:, 0], points[:, 2]
    share = np.linalg.solve(np.array([[1.0, 1.0, 1.0], x, z]), [1.0, COG[0], COG[2]])
    np.testing.assert_allclose(-forces[:, 1], WEIGHT * share, rtol=1e-9)
    assert np.ptp(share) > 0.1  # the shares really differ


def _two_bodies(joint_rotational: float) -> dict:
    data = machine_dict()
    data["bodies"].append(
        {
            "name": "head",
            "mass": 150.0,
            "cog": [-0.35, 1.2, 0.2],
            "inertia": [[9.0, 1.0, -0.5], [1.0, 7.0, 0.8], [-0.5, 0.8, 8.0]],
        }
    )
    data["joints"] = [
        {
            "name": f"J{i}",
            "bodies": ["frame", "head"],
            "at": list(at),
            "stiffness": [2.0e7, 3.0e7, 2.5e7],
            "rotational_stiffness": [joint_rotational] * 3,
        }
        for i, at in enumerate([(-0.45, 1.0, 0.05), (-0.2, 1.0, 0.35)])
    ]
    return data


def test_two_bodies_on_joints_with_rotational_stiffness_pass_their_weight_and_no_moment():
    result = mountopt.analyze(load_problem_dict(_two_bodies(5.0e5)))
    total = MASS + 150.0
    cog = (MASS * np.array(COG) + 150.0 * np.array([-0.35, 1.2, 0.2])) / total
    forces = _forces(result)
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, -total * G, 0.0], atol=TOL * total * G)
    # joint forces and moments are internal: about the machine's centre of gravity the floor
    # forces have no moment
    arms = np.array([at for _, at, *_ in MOUNTS]) - cog
    np.testing.assert_allclose(np.cross(arms, forces).sum(axis=0), 0.0, atol=TOL * total * G)


def test_a_mechanism_under_gravity_gets_no_false_equilibrium():
    # Two joints without rotational stiffness leave the head free to turn about the line
    # through them, and its weight (centre of gravity off that line) loads that motion: no
    # static equilibrium exists. analyze must say so (DESIGN: the static state is not given,
    # with a "static state:" warning naming the motion), not report mount forces that do not
    # carry the weight. Found by this suite: the Cholesky factor of the numerically singular
    # stiffness succeeded and its solution (rotations of 1e10 rad) was returned unchecked,
    # with floor forces off the weight by 0.2 %. The free motion is now found from the
    # structure before the solve (dynamics.support), as the batch statics do.
    result = mountopt.analyze(load_problem_dict(_two_bodies(0.0)))
    assert np.all(np.isnan(_forces(result)))
    static = [w for w in result.warnings if w.startswith("static state:")]
    assert len(static) == 1 and "body 'head'" in static[0] and "rotation" in static[0]


def test_a_mechanism_gravity_does_not_load_keeps_its_static_state():
    # The same hinge with the head's centre of gravity on the hinge line: the hinge is still
    # free, but gravity does no work on it (its moment about a line through the centre of
    # gravity vanishes), so the equilibrium exists on the other motions and must be given,
    # carrying the whole weight. A refusal based on "a free motion exists" rather than on
    # "gravity does work on it" fails here.
    data = _two_bodies(0.0)
    data["bodies"][1]["cog"] = [-0.325, 1.0, 0.2]  # midpoint of the two joints
    result = mountopt.analyze(load_problem_dict(data))
    assert any("rotation" in w and "'head'" in w for w in result.warnings)  # hinge named
    assert not any(w.startswith("static state:") for w in result.warnings)
    total = MASS + 150.0
    forces = _forces(result)
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, -total * G, 0.0], atol=TOL * total * G)
