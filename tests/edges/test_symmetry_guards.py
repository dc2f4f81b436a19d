"""The mirror reduction of `solve` is used only where the whole problem is mirror-symmetric.

`solve` evaluates one design per mirror orbit (`search.mirror_images_skipped` counts the
others). On the mirror box every orbit has two designs of equal objective; each variant
breaks the mirror through one part of the problem only (the excitation, a fixed mount's
stiffness or axes, a candidate list, a joint, the response point), so only the check of
`group_symmetries` for that part can see it. For each: no image may be skipped, and the
optimum equals the brute force over every design by `analyze` (see `mirror_box.py`).

The load ranges make every mirror-symmetric design infeasible (a soft/medium pair carries
1513/2017 N, a same-type pair 1765 N each, between the soft and medium ranges), so the
optimum is one of a mirror pair; the variants make the two differ, and with the excitation
on either side of the plane one of the two optima is not the canonical member of its orbit:
a false mirror then returns its worse image.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.optimize.solve import solve

from .mirror_box import box_dict, brute_force, problem

REL = 1e-9  # solve reports the analyze objective of its design; both are the same sums


def _check_against_brute_force(data: dict, expect_skipped: bool | None = False):
    result = solve(problem(data))
    best = brute_force(data)
    assert best is not None
    assert result.status == "optimal"
    assert result.objective == pytest.approx(best[0], rel=REL)
    if best[1] is not None:  # a unique optimum (mirror images tie)
        chosen = {m.name: m.type for m in result.mounts}
        assert {name: chosen[name] for name in best[1]} == best[1]
    skipped = result.search["mirror_images_skipped"]
    if expect_skipped is not None:  # None: a symmetric problem the reduction may leave out
        assert (skipped > 0) if expect_skipped else (skipped == 0)
    return result


def test_symmetric_box_skips_mirror_images_and_stays_optimal():
    # the reduction really acts on the symmetric problem (otherwise the variants prove nothing)
    _check_against_brute_force(box_dict(), expect_skipped=True)


@pytest.mark.parametrize("side", [0.35, -0.35])
def test_off_plane_excitation_is_not_mirrored(side):
    data = box_dict()
    data["excitations"][0]["at"][2] = side
    _check_against_brute_force(data)


def test_out_of_plane_excitation_direction_is_not_mirrored():
    data = box_dict()
    data["excitations"][0]["direction"] = [0.2, 1.0, 0.4]
    _check_against_brute_force(data)


def _fixed_rear_mounts(data: dict, k3, k4, axes3=None, axes4=None) -> dict:
    """M3, M4 fixed by explicit stiffness (and axes); M1, M2 stay free (9 designs)."""
    for mount, k, axes in zip(data["mounts"][2:], (k3, k4), (axes3, axes4), strict=True):
        del mount["types"]
        mount["stiffness"] = list(k)
        mount["damping"] = [0.002 * v for v in k]
        if axes is not None:
            mount["axes"] = axes
    return data


K_REAR = (1.0e5, 2.0e5, 1.2e5)


def test_symmetric_fixed_mounts_stay_optimal():
    # the search does not use the mirror when some mounts are fixed (conservative, allowed)
    _check_against_brute_force(_fixed_rear_mounts(box_dict(), K_REAR, K_REAR), None)


def test_unequal_stiffness_of_mirror_placed_mounts_breaks_the_mirror():
    data = _fixed_rear_mounts(box_dict(), K_REAR, (1.0e5, 2.8e5, 1.2e5))
    _check_against_brute_force(data)


def _tilted_about_x(angle_deg: float) -> list[list[float]]:
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    return [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]


def test_mirrored_inclined_mounts_stay_optimal():
    # tilted by +20° and −20° about x: mirror images of each other through z = 0
    data = _fixed_rear_mounts(
        box_dict(), K_REAR, K_REAR, _tilted_about_x(20.0), _tilted_about_x(-20.0)
    )
    _check_against_brute_force(data, expect_skipped=None)


def test_same_tilt_on_mirror_placed_mounts_breaks_the_mirror():
    # both tilted by +20°: the reflection of one is tilted by −20°, not the other
    data = _fixed_rear_mounts(
        box_dict(), K_REAR, K_REAR, _tilted_about_x(20.0), _tilted_about_x(20.0)
    )
    _check_against_brute_force(data)


def test_different_candidate_lists_break_the_mirror():
    data = box_dict()
    data["mounts"][1]["types"] = ["soft", "medium"]  # M2 cannot be hard, M1 can
    _check_against_brute_force(data)


def test_reordered_candidate_lists_break_the_mirror():
    # the same names in another order: group indices of the two mounts mean other types
    data = box_dict()
    data["mounts"][1]["types"] = ["medium", "soft", "hard"]
    _check_against_brute_force(data)


def _with_head(joint_z: tuple[float, float], joint_k=((3e7,) * 3, (3e7,) * 3)) -> dict:
    data = box_dict()
    data["bodies"].append(
        {
            "name": "head",
            "mass": 5.0,  # light: the load ranges of mirror_box still single out mixed pairs
            "cog": [0.12, 0.95, 0.0],
            "inertia": [[0.05, 0.0, 0.0], [0.0, 0.06, 0.0], [0.0, 0.0, 0.055]],
        }
    )
    data["joints"] = [
        {
            "name": f"J{i}",
            "bodies": ["box", "head"],
            "at": [0.12, 0.8, z],
            "stiffness": list(k),
            "rotational_stiffness": [2e5, 2e5, 2e5],  # two joints alone leave a hinge
        }
        for i, (z, k) in enumerate(zip(joint_z, joint_k, strict=True))
    ]
    return data


def test_joints_placed_off_the_mirror_break_it():
    _check_against_brute_force(_with_head((0.2, -0.1)))


def test_unequal_joint_stiffness_breaks_the_mirror():
    data = _with_head((0.2, -0.2), ((3e7,) * 3, (3e7, 1e7, 3e7)))
    _check_against_brute_force(data)


def test_symmetric_joints_keep_the_mirror():
    _check_against_brute_force(_with_head((0.2, -0.2)), expect_skipped=True)


@pytest.mark.parametrize("side", [0.3, -0.3])
def test_off_plane_response_point_breaks_the_mirror(side):
    # Fails on the code of this commit: group_symmetries does not look at design.point, so
    # 34 of 81 designs are skipped as mirror images although their displacement at a point
    # off the plane differs from their image's. With the point at z = −0.3 m solve returns
    # "optimal" 9.208e-6 m where the optimum (search without the mirror) is 8.866e-6 m.
    data = box_dict()
    data["design"].update(
        {"objective": "displacement", "point": [0.5, 0.7, side], "point_body": "box"}
    )
    result = solve(problem(data))
    assert result.search["mirror_images_skipped"] == 0


def test_response_point_on_the_plane_keeps_the_mirror():
    data = box_dict()
    data["design"].update(
        {"objective": "displacement", "point": [0.5, 0.7, 0.0], "point_body": "box"}
    )
    assert solve(problem(data)).search["mirror_images_skipped"] > 0


def _floor_case(direction, wave=None) -> dict:
    data = box_dict()
    floor = {"name": "tram", "direction": list(direction), "displacement": 1e-5}
    if wave is not None:
        floor.update({"wave_speed": 150.0, "wave_direction": list(wave)})
    data["floor_excitations"] = [floor]
    data["design"].update(
        {"objective": "floor_motion", "point": [0.12, 0.9, 0.0], "point_body": "box"}
    )
    return data


@pytest.mark.parametrize(
    ("direction", "wave"),
    [((0.0, 1.0, 0.3), None), ((0.0, 1.0, -0.3), None), ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0))],
    ids=["floor-motion-+z", "floor-motion--z", "wave-along-z"],
)
def test_off_plane_floor_excitation_breaks_the_mirror(direction, wave):
    # Fails on the code of this commit: group_symmetries does not look at the floor
    # excitations. With the floor moving along (0, 1, −0.3) solve returns "optimal"
    # 9.558e-5 m where the optimum (search without the mirror) is 8.957e-5 m.
    result = solve(problem(_floor_case(direction, wave)))
    assert result.search["mirror_images_skipped"] == 0
