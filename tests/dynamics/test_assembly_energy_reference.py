"""Assembly of M, C, B, H against energies written out point by point (no Jacobian of mountopt).

The reference builds nothing from `mountopt.dynamics`: for a unit motion δ of the model's
coordinates it moves every element's point with numpy.cross (u(P) = u_C + φ × (P − C),
eq. 30), forms the element's local deformation R_s (u_i(P) − u_j(P)) and relative rotation
R_s (φ_i − φ_j) (eq. 13–17), and sums the bilinear strain energy e₁ᵀ diag(k) e₂ (eq. 9).
δ₁ᵀ C δ₂ over unit motions gives each entry of C; the same with b, η k, and the kinetic energy
m v₁·v₂ + ω₁ᵀ I ω₂ (eq. 11–12) for M. The instances are random: several bodies at random
centres of mass with products of inertia, joints and mounts at random points with random
rotated axes and unequal stiffness on all six local axes, random subsets of kept coordinates.
So a flipped lever-arm sign, a transposed R, a dropped second end or rotation block, a
swapped damping/stiffness or a kept-coordinate slip changes some entry by O(1).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mountopt.dynamics import assembly
from mountopt.dynamics.assembly import COORDINATES, Model, assemble
from mountopt.dynamics.elements import ElasticElement
from mountopt.dynamics.mass import RigidBody

# Sums of a few dozen products of O(1e5) numbers: equal to round-off (1e-9 relative).
RTOL = 1e-9


def _body(rng, i):
    a = rng.uniform(0.2, 1.0, 3)
    mass = rng.uniform(50.0, 500.0)
    box = mass / 12 * np.diag([a[1] ** 2 + a[2] ** 2, a[0] ** 2 + a[2] ** 2, a[0] ** 2 + a[1] ** 2])
    turn = Rotation.random(random_state=rng).as_matrix()
    return RigidBody(f"B{i}", mass, rng.uniform(-1.0, 1.0, 3), turn @ box @ turn.T)


def _element(rng, i, n_bodies, mount):
    first = int(rng.integers(n_bodies))
    second = None if mount else int((first + rng.integers(1, n_bodies)) % n_bodies)
    return ElasticElement(
        name=f"E{i}",
        first_body=first,
        second_body=second,
        position=rng.uniform(-1.5, 1.5, 3),
        axes=Rotation.random(random_state=rng).as_matrix(),
        stiffness=rng.uniform(1e4, 1e6, 3),
        damping=rng.uniform(10.0, 1e3, 3),
        rotational_stiffness=rng.uniform(1e2, 1e4, 3),
        rotational_damping=rng.uniform(1.0, 50.0, 3),
        loss_factor=rng.uniform(0.0, 0.3, 3),
        rotational_loss_factor=rng.uniform(0.0, 0.3, 3),
    )


def random_model(rng, n_bodies=None, dofs=None):
    n_bodies = int(rng.integers(1, 4)) if n_bodies is None else n_bodies
    bodies = [_body(rng, i) for i in range(n_bodies)]
    n_joints = int(rng.integers(1, 3)) if n_bodies > 1 else 0
    elements = [_element(rng, i, n_bodies, mount=False) for i in range(n_joints)]
    elements += [_element(rng, n_joints + i, n_bodies, mount=True) for i in range(3)]
    if dofs is None:
        keep = rng.random(6) < 0.7
        keep[rng.integers(6)] = True
        dofs = tuple(c for c, k in zip(COORDINATES, keep, strict=True) if k)
    order = rng.permutation(len(elements))
    return Model(tuple(bodies), tuple(elements[i] for i in order), dofs=dofs)


def _full_motion(model: Model, delta: np.ndarray) -> np.ndarray:
    """The kept coordinates δ spread over all 6 coordinates of every body, shape (N, 6)."""
    per_body = [COORDINATES.index(c) for c in COORDINATES if c in model.dofs]
    motion = np.zeros((len(model.bodies), 6))
    motion[:, per_body] = delta.reshape(len(model.bodies), len(per_body))
    return motion


def _point_motion(body: RigidBody, motion: np.ndarray, point: np.ndarray) -> np.ndarray:
    return motion[:3] + np.cross(motion[3:], point - body.cog)


def _deformation(model: Model, element: ElasticElement, delta: np.ndarray) -> np.ndarray:
    motion = _full_motion(model, delta)
    ends = [(element.first_body, 1.0), (element.second_body, -1.0)]
    du, dphi = np.zeros(3), np.zeros(3)
    for body, sign in ends:
        if body is not None:
            du += sign * _point_motion(model.bodies[body], motion[body], element.position)
            dphi += sign * motion[body][3:]
    return np.concatenate([element.axes @ du, element.axes @ dphi])


def _energy_matrix(model: Model, diagonal) -> np.ndarray:
    """Entry (a, b): Σ_s e_s(unit a) · diag(d_s) e_s(unit b)."""
    n = model.n_dofs
    units = np.eye(n)
    out = np.zeros((n, n))
    for element in model.elements:
        d = diagonal(element)
        e = np.array([_deformation(model, element, units[a]) for a in range(n)])
        out += e @ np.diag(d) @ e.T
    return out


def _kinetic_matrix(model: Model) -> np.ndarray:
    n = model.n_dofs
    units = np.eye(n)
    out = np.zeros((n, n))
    for a in range(n):
        for b in range(n):
            ma, mb = _full_motion(model, units[a]), _full_motion(model, units[b])
            out[a, b] = sum(
                body.mass * ma[i, :3] @ mb[i, :3] + ma[i, 3:] @ body.inertia @ mb[i, 3:]
                for i, body in enumerate(model.bodies)
            )
    return out


def _close(actual, expected):
    scale = max(np.max(np.abs(expected)), 1e-300)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=RTOL * scale)


@pytest.mark.parametrize("seed", range(12))
def test_assembled_matrices_equal_the_energies_of_moved_points(seed):
    rng = np.random.default_rng(seed)
    model = random_model(rng)
    matrices = assemble(model)
    _close(matrices.mass, _kinetic_matrix(model))
    _close(matrices.stiffness, _energy_matrix(model, lambda e: e.stiffness6))
    _close(matrices.damping, _energy_matrix(model, lambda e: e.damping6))
    _close(
        matrices.hysteretic,
        _energy_matrix(model, lambda e: e.loss_factor6 * e.stiffness6),
    )


def test_a_model_without_loss_factors_has_a_zero_hysteretic_matrix():
    rng = np.random.default_rng(5)
    model = random_model(rng, n_bodies=2, dofs=COORDINATES)
    lossless = Model(
        model.bodies,
        tuple(
            ElasticElement(e.name, e.first_body, e.second_body, e.position, e.axes,
                           e.stiffness, e.damping, e.rotational_stiffness)
            for e in model.elements
        ),
    )  # fmt: skip
    matrices = assemble(lossless)
    assert matrices.hysteretic.shape == (12, 12)
    assert not np.any(matrices.hysteretic)
    _close(matrices.damping, _energy_matrix(lossless, lambda e: e.damping6))


@pytest.mark.parametrize("seed", range(6))
def test_element_jacobians_give_the_deformation_of_moved_points(seed):
    rng = np.random.default_rng(100 + seed)
    model = random_model(rng)
    delta = rng.standard_normal(model.n_dofs)
    stacked = model.element_jacobians
    assert stacked.shape == (len(model.elements), 6, model.n_dofs)
    for s, element in enumerate(model.elements):
        expected = _deformation(model, element, delta)
        _close(stacked[s] @ delta, expected)
        _close(model.element_jacobian(element) @ delta, expected)


def test_a_model_without_elements_has_an_empty_jacobian_stack_and_zero_stiffness():
    rng = np.random.default_rng(3)
    model = Model((_body(rng, 0), _body(rng, 1)), (), dofs=("y", "rz"))
    assert model.element_jacobians.shape == (0, 6, 4)
    matrices = assemble(model)
    assert matrices.stiffness.shape == (4, 4) and not np.any(matrices.stiffness)
    _close(matrices.mass, _kinetic_matrix(model))


@pytest.mark.parametrize("seed", range(6))
def test_point_jacobian_and_point_load_are_the_motion_and_virtual_work_of_the_point(seed):
    rng = np.random.default_rng(200 + seed)
    model = random_model(rng)
    body = int(rng.integers(len(model.bodies)))
    point, force = rng.uniform(-1, 1, 3), rng.uniform(-100, 100, 3)
    delta = rng.standard_normal(model.n_dofs)
    motion = _full_motion(model, delta)[body]
    moved = _point_motion(model.bodies[body], motion, point)
    _close(model.point_jacobian(body, point) @ delta, moved)
    # virtual work of the force on the point's motion = generalised force · δ
    assert model.point_load(body, point, force) @ delta == pytest.approx(force @ moved, rel=1e-9)


@pytest.mark.parametrize("vertical", [0, 1, 2])
def test_gravity_load_is_the_work_of_the_weights_on_the_vertical_motion(vertical):
    rng = np.random.default_rng(7 + vertical)
    model = random_model(rng, n_bodies=3, dofs=COORDINATES)
    model = Model(model.bodies, model.elements, vertical=vertical, gravity=9.5)
    delta = rng.standard_normal(model.n_dofs)
    motion = _full_motion(model, delta)
    work = sum(-b.mass * 9.5 * motion[i, vertical] for i, b in enumerate(model.bodies))
    assert model.gravity_load() @ delta == pytest.approx(work, rel=1e-12)


def test_kept_coordinates_labels_and_mounts_of_a_reduced_model():
    rng = np.random.default_rng(11)
    model = random_model(rng, n_bodies=2, dofs=("rz", "x", "y"))  # order given is not kept
    # kept coordinates are in COORDINATES order per body, bodies in order
    np.testing.assert_array_equal(model.kept, [0, 1, 5, 6, 7, 11])
    assert model.n_dofs == 6
    assert model.coordinate_labels == ("B0.x", "B0.y", "B0.rz", "B1.x", "B1.y", "B1.rz")
    np.testing.assert_array_equal(model.cogs, [b.cog for b in model.bodies])
    assert model.mounts == tuple(e for e in model.elements if e.second_body is None)
    assert len(model.mounts) == 3


@pytest.mark.parametrize("bad", [-1, 2])
def test_an_element_on_a_missing_body_is_refused(bad):
    rng = np.random.default_rng(1)
    body = [_body(rng, 0), _body(rng, 1)]
    element = (
        ElasticElement("J", 0, bad, np.zeros(3))
        if bad < 0
        else ElasticElement("J", bad, 0, np.zeros(3))
    )
    with pytest.raises(ValueError, match=f"^element 'J' refers to body index {bad}$"):
        Model(tuple(body), (element,))


@pytest.mark.parametrize("dofs", [("y", "q"), ("y", "y"), ()])
def test_bad_kept_coordinates_are_refused_with_the_whole_message(dofs):
    rng = np.random.default_rng(1)
    expected = f"dofs must be distinct names from {COORDINATES}, got {dofs}"
    with pytest.raises(ValueError) as info:
        Model((_body(rng, 0),), (), dofs=dofs)
    assert str(info.value) == expected


def test_an_overflowing_stiffness_names_only_the_culprit_and_the_matrix():
    rng = np.random.default_rng(2)
    body = _body(rng, 0)
    fine = ElasticElement("fine", 0, None, [0.3, 0.0, 0.2], stiffness=[1e5] * 3)
    huge = ElasticElement("huge", 0, None, [-1.9, 0.0, 1.3], stiffness=[1e308] * 3)
    model = Model((body,), (fine, huge))
    with np.errstate(over="ignore", invalid="ignore"), pytest.raises(ValueError) as info:
        assemble(model)
    message = str(info.value)
    assert message == (
        "the assembled stiffness matrix overflows (values beyond 1.8e308); elements huge are "
        "too stiff for their lever arms: use realistic values"
    )


def test_an_overflowing_damping_names_the_damping_matrix():
    rng = np.random.default_rng(2)
    body = _body(rng, 0)
    huge = ElasticElement("wet", 0, None, [0.5, 0.0, 0.5], damping=[1e308, 0.0, 0.0])
    with (
        np.errstate(over="ignore", invalid="ignore"),
        pytest.raises(ValueError, match=r"^the assembled damping matrix overflows"),
    ):
        assemble(Model((body,), (huge,)))


def test_standard_gravity_is_the_default():
    assert assembly.STANDARD_GRAVITY == 9.80665  # m/s², CGPM 1901 (exact by definition)
    rng = np.random.default_rng(0)
    assert Model((_body(rng, 0),), ()).gravity == 9.80665
