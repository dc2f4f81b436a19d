"""`group_symmetries` keeps exactly the mirrors the whole problem has, part by part.

The machine of `small_problems.symmetric_data` is mirror-symmetric about x = 0 and z = 0
(mounts M1 (+,+), M2 (+,−), M3 (−,+), M4 (−,−)); its group is the z mirror [1, 0, 3, 2],
the x mirror [2, 3, 0, 1] and their composition, the half turn [3, 2, 1, 0]. Each case
breaks the symmetry through one part only — the excitation, a candidate list, the stiffness
of fixed mounts, the response point, a joint, a floor wave — once so that no mirror remains
and once so that the z mirror remains, and the test asserts the permutations found, directly.

Then `solve` against a brute force over every design. For the single-body cases the brute
force is the plain evaluation below: numpy and scipy only, written from DESIGN §2 and §5
(u(P) = u + φ × r by numpy.cross, C = Σ Gᵀ k G, scipy.linalg.eigh, one static solve, a stacked
numpy solve over the 101 speeds), sharing no code with mountopt. The two-body (joint) and
floor-wave cases use `tests/optimize/reference.py` (the numpy kernel design by design, no
search code), since the plain evaluation has neither joints nor floor excitation.
"""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest
import scipy.linalg

from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator
from mountopt.optimize.symmetry import MIRROR_TOLERANCE, group_symmetries, mirror_mismatch

from ..optimize.reference import best_design
from ..optimize.small_problems import TYPES, load, symmetric_data

G = 9.80665  # m/s², the loader's default gravity
SPEEDS = 101  # DESIGN §5: T is the maximum over numpy.linspace(speed_range, 101)
Z_MIRROR = [1, 0, 3, 2]
X_MIRROR = [2, 3, 0, 1]
HALF_TURN = [3, 2, 1, 0]
K_REAR = [1.0e5, 2.0e5, 1.2e5]  # N/m, the soft type's stiffness for the fixed rear mounts


def _found(data: dict, samples: int = 8) -> list[list[int]]:
    """The permutations kept; ``samples=0`` leaves out the sampled confirmation, so only the
    checks on the data (the proof) decide."""
    problem = load(copy.deepcopy(data))
    space = design_space(problem)
    found = group_symmetries(space, LayoutEvaluator(space), samples=samples)
    return sorted(p.tolist() for p in found)


# --- the cases: (name, broken everywhere, broken but for the z mirror) -------------------


def _excitation(z: float) -> dict:
    data = symmetric_data()
    data["excitations"][0]["at"] = [0.2, 1.2, z]  # off x = 0, and off z = 0 when z != 0
    return data


def _candidates(both: bool) -> dict:
    data = symmetric_data()
    for mount in data["mounts"][: 2 if both else 1]:
        mount["types"] = ["soft", "medium"]  # M1 (and its z image M2) offer fewer types
    return data


def _fixed_rear(scale4: float) -> dict:
    data = symmetric_data()
    for mount, scale in zip(data["mounts"][2:], (1.0, scale4), strict=True):
        del mount["types"]
        mount["stiffness"] = [scale * k for k in K_REAR]
        mount["damping"] = [0.002 * scale * k for k in K_REAR]
    return data


def _point(z: float) -> dict:
    data = symmetric_data()
    data["design"].update(objective="displacement", point=[0.4, 0.9, z], point_body="base")
    return data


def _joints(z: float) -> dict:
    data = symmetric_data(two_bodies=True)
    data["joints"][0]["at"][2] = z
    data["joints"][1]["at"][2] = z
    data["joints"][0]["stiffness"] = [5.0e7, 1.5e8, 5.0e7]  # J0 (x = 0.5) stiffer along y
    return data


def test_joint_stiffness_along_the_line_of_the_joints_keeps_the_mirror():
    # Not a false mirror: springs along x at (±0.5, 0.8, 0) deform by u_x + φ_y r_z − φ_z r_y,
    # with no x lever arm, so the matrices read only the sum of the two x stiffnesses (and
    # rotational stiffness has no lever arm at all). The check reads matrices, not fields.
    data = symmetric_data(two_bodies=True)
    data["joints"][0]["stiffness"] = [6.0e7, 1.0e8, 5.0e7]
    data["joints"][1]["stiffness"] = [4.0e7, 1.0e8, 5.0e7]
    data["joints"][0]["rotational_stiffness"] = [3.0e4, 2.0e4, 1.0e4]
    assert _found(data) == sorted([Z_MIRROR, X_MIRROR, HALF_TURN])


def _floor_wave(angle: float) -> dict:
    data = symmetric_data()
    data["floor_excitations"] = [
        {
            "name": "wave",
            "direction": [0.0, 1.0, 0.0],
            "displacement": 1e-5,
            "wave_speed": 60.0,
            "wave_direction": [np.cos(angle), 0.0, np.sin(angle)],
        }
    ]
    data["design"].update(objective="floor_transmissibility", point=[0.0, 0.9, 0.0],
                          point_body="base")  # fmt: skip
    return data


def _tilted(angle_deg: float) -> list[list[float]]:
    """Local axes of a mount tilted about x (rows: local x, y, z in global axes)."""
    c, s = np.cos(np.deg2rad(angle_deg)), np.sin(np.deg2rad(angle_deg))
    return [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]


def _mount_axes(mirrored: bool) -> dict:
    data = symmetric_data()
    # mirrored: M1, M2 tilted by +20°/−20° and M3, M4 by +5°/−5°, mirror images through z = 0
    # (not through x = 0); otherwise +20° on M1, M2, M3 and +5° on M4: no mirror (the
    # reflection of a +θ mount through z = 0 is a −θ one)
    angles = (20.0, -20.0, 5.0, -5.0) if mirrored else (20.0, 20.0, 20.0, 5.0)
    for mount, angle in zip(data["mounts"], angles, strict=True):
        mount["axes"] = _tilted(angle)
    return data


CASES = {
    "free-mount axes": (lambda: _mount_axes(False), lambda: _mount_axes(True)),
    "excitation": (lambda: _excitation(0.15), lambda: _excitation(0.0)),
    "candidate list": (lambda: _candidates(False), lambda: _candidates(True)),
    "fixed-mount stiffness": (lambda: _fixed_rear(1.5), lambda: _fixed_rear(1.0)),
    "response point": (lambda: _point(0.3), lambda: _point(0.0)),
    "joint": (lambda: _joints(0.1), lambda: _joints(0.0)),
    "floor wave": (lambda: _floor_wave(0.5), lambda: _floor_wave(0.0)),
}


def test_the_symmetric_machine_has_both_mirrors_and_the_half_turn():
    assert _found(symmetric_data()) == sorted([Z_MIRROR, X_MIRROR, HALF_TURN])
    assert _found(symmetric_data(two_bodies=True)) == sorted([Z_MIRROR, X_MIRROR, HALF_TURN])


@pytest.mark.parametrize("samples", [8, 0], ids=["confirmed", "data checks alone"])
@pytest.mark.parametrize("case", list(CASES))
def test_a_part_broken_across_both_planes_leaves_no_mirror(case, samples):
    assert _found(CASES[case][0](), samples) == []


@pytest.mark.parametrize("samples", [8, 0], ids=["confirmed", "data checks alone"])
@pytest.mark.parametrize("case", list(CASES))
def test_a_part_symmetric_about_z_only_leaves_the_z_mirror(case, samples):
    # Fixed mounts are candidates named after their mount ("M3", "M4"), so mirror-placed
    # fixed mounts never match and the reduction leaves that mirror out: conservative (the
    # search then enumerates every design), which the brute-force test below confirms.
    expected = [] if case == "fixed-mount stiffness" else [Z_MIRROR]
    assert _found(CASES[case][1](), samples) == expected


@pytest.mark.parametrize("case", ["excitation", "response point", "joint", "floor wave"])
def test_the_sampled_confirmation_alone_sees_each_false_mirror(case):
    # The second line of defence: evaluated in full, every design and its image under a
    # mirror the broken part does not have differ (beyond MIRROR_TOLERANCE) for some design.
    # (A candidate list or fixed mounts it cannot see: their shared choices are the same types.)
    problem = load(CASES[case][0]())
    space = design_space(problem)
    evaluator = LayoutEvaluator(space)
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    for perm in (Z_MIRROR, X_MIRROR, HALF_TURN):
        assert mirror_mismatch(evaluator, choices, np.array(perm)) > MIRROR_TOLERANCE, perm


# --- solve against the brute force ------------------------------------------------------


def _jacobian(point: np.ndarray, cog: np.ndarray) -> np.ndarray:
    """Displacement of the point (rows x, y, z) per unit motion (columns u, φ) of the body."""
    columns = []
    for j in range(6):
        u, phi = np.zeros(3), np.zeros(3)
        (u if j < 3 else phi)[j % 3] = 1.0
        columns.append(u + np.cross(phi, point - cog))
    return np.array(columns).T


def plain_evaluation(data: dict, chosen: dict[str, str]) -> tuple[bool, float, float | None]:
    """(feasible, transmissibility, point displacement [m]) of one design of one body.

    Mount axes are the global ones (local y vertical). Feasible: no mode in
    [speed_range[0]/ratio, speed_range[1]·ratio] and every catalogue mount's static load in its
    type's load range. T = max over speeds of |Σ_s f_s| / amplitude; the displacement is the
    largest |u(P)| over the speeds.
    """
    (body,) = data["bodies"]
    mass, cog = body["mass"], np.array(body["cog"], dtype=float)
    mass_matrix = scipy.linalg.block_diag(mass * np.eye(3), np.array(body["inertia"]))
    mounts = []
    for mount in data["mounts"]:
        if "types" in mount:
            k, b, load_range, _ = TYPES[chosen[mount["name"]]]
        else:
            k, b, load_range = mount["stiffness"], mount["damping"], None
        jac = _jacobian(np.array(mount["at"], dtype=float), cog)
        mounts.append((jac, np.array(k), np.array(b), load_range))
    stiffness = sum(j.T @ np.diag(k) @ j for j, k, _, _ in mounts)
    damping = sum(j.T @ np.diag(b) @ j for j, _, b, _ in mounts)
    freq = np.sqrt(scipy.linalg.eigh(stiffness, mass_matrix, eigvals_only=True)) / (2 * np.pi)
    low, high = data["operation"]["speed_range"]
    ratio = data["design"]["isolation_ratio"]
    isolated = not np.any((freq >= low / ratio) & (freq <= high * ratio))
    static = scipy.linalg.solve(stiffness, [0.0, -mass * G, 0.0, 0.0, 0.0, 0.0], assume_a="pos")
    loads_ok = all(r is None or r[0] <= -k[1] * (j @ static)[1] <= r[1] for j, k, _, r in mounts)
    (exc,) = data["excitations"]
    direction = np.array(exc["direction"], dtype=float)
    force = exc["amplitude"] * direction / np.linalg.norm(direction)
    arm = np.array(exc["at"], dtype=float) - cog
    load_vector = np.concatenate([force, np.cross(arm, force)])
    omega = 2 * np.pi * np.linspace(low, high, SPEEDS)
    z = stiffness - omega[:, None, None] ** 2 * mass_matrix + 1j * omega[:, None, None] * damping
    delta = np.linalg.solve(z, np.broadcast_to(load_vector, (SPEEDS, 6))[..., None])[..., 0]
    total = sum((k + 1j * omega[:, None] * b) * (delta @ j.T) for j, k, b, _ in mounts)
    transmissibility = float(np.linalg.norm(total, axis=1).max()) / exc["amplitude"]
    displacement = None
    if "point" in data["design"]:
        point_jac = _jacobian(np.array(data["design"]["point"], dtype=float), cog)
        displacement = float(np.linalg.norm(delta @ point_jac.T, axis=1).max())
    return isolated and loads_ok, transmissibility, displacement


def _plain_optimum(data: dict) -> tuple[float, dict]:
    free = [m for m in data["mounts"] if "types" in m]
    objective = 2 if data["design"]["objective"] == "displacement" else 1
    best = (np.inf, None)
    for combo in itertools.product(*(m["types"] for m in free)):
        chosen = {m["name"]: t for m, t in zip(free, combo, strict=True)}
        values = plain_evaluation(data, chosen)
        if values[0] and values[objective] < best[0]:
            best = (values[objective], chosen)
    return best


SINGLE_BODY = ["excitation", "candidate list", "fixed-mount stiffness", "response point"]


@pytest.mark.parametrize("variant", [0, 1], ids=["no mirror", "z mirror"])
@pytest.mark.parametrize("case", SINGLE_BODY)
def test_solve_equals_the_plain_brute_force(case, variant):
    data = CASES[case][variant]()
    value, _ = _plain_optimum(data)
    assert np.isfinite(value), "the case must have a feasible design to prove anything"
    result = solve(load(copy.deepcopy(data)))
    assert result.status == "optimal"
    # 1e-9: the same sums by other factorisations (eigh/solve of 6×6 systems, ≈1e-14).
    assert result.objective == pytest.approx(value, rel=1e-9)
    chosen = {m.name: m.type for m in result.mounts if m.name in _free_names(data)}
    feasible, *values = plain_evaluation(data, chosen)
    objective = values[1] if data["design"]["objective"] == "displacement" else values[0]
    assert feasible and objective == pytest.approx(value, rel=1e-9)  # the design it names


def _free_names(data: dict) -> set[str]:
    return {m["name"] for m in data["mounts"] if "types" in m}


@pytest.mark.parametrize("variant", [0, 1], ids=["no mirror", "z mirror"])
@pytest.mark.parametrize("case", ["joint", "floor wave"])
def test_solve_equals_the_kernel_brute_force(case, variant):
    problem = load(CASES[case][variant]())
    value, _ = best_design(problem)
    assert np.isfinite(value)
    result = solve(problem)
    assert result.status == "optimal"
    # 1e-9: the batched evaluator and the kernel solve the same systems differently.
    assert result.objective == pytest.approx(value, rel=1e-9)
