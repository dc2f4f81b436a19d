"""Mirror symmetries of a model: permutations of the mounts that map the problem onto itself.

A reflection x ↦ c + (x − c) Q through a vertical plane containing the centre of gravity c
maps body i onto body π(i) and element s onto element σ(s). It acts on the coordinates by a
signed permutation T: the translations of body i go to those of π(i) times Q, its rotations
(pseudo-vectors) to those of π(i) times det(Q)·Q = −Q. If the data every objective and
constraint reads are invariant,

- T M Tᵀ = M, T C₀ Tᵀ = C₀, T B₀ Tᵀ = B₀, T H₀ Tᵀ = H₀ (bodies, joints with their damping,
  rotational stiffness and loss factors),
- T (G_sᵀ e_a e_aᵀ G_s) Tᵀ = G_σ(s)ᵀ e_a e_aᵀ G_σ(s) for every local axis a of every mount,
  and mounts s and σ(s) offer the same candidates with bit-equal values of everything the
  search reads of them (stiffness after the mount's scale, damping, loss factors, dynamic
  ratio, load rating, price, force curve, frequency table); the type written on a mount is
  not read by the search and is not compared,
- T g = g (gravity), {T Q_e} = {±Q_e} (force excitations, as a set),
- J_p Tᵀ = Q J_p (the design point maps onto itself),
- T v_s,a = ±v_σ(s),a and equal travel times τ_s = τ_σ(s) (floor excitations: direction,
  wave direction and speed),

then the mirrored design (mount s takes the type of σ(s)) has δ' = T δ for every load and
frequency, hence equal frequencies, static loads, compressions, tilts, decoupling shares,
floor-force magnitudes and point motions. These conditions are checked on the evaluator's own
arrays (what the search reads), not on a list of problem fields; a permutation that passes
them is then confirmed by evaluating designs and their mirror images in full
(:func:`mirror_mismatch`), and solve re-checks the chosen design the same way.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..dynamics.frequency_dependent import PropertyTable
from .space import DesignSpace

__all__ = ["group_symmetries", "is_canonical", "mirror_mismatch"]

#: Relative agreement required of invariant data and of a design and its mirror image [-]:
#: round-off of assembling the same sums in another order (≈1e-15) with ample margin.
MIRROR_TOLERANCE = 1e-9


def _match(points: np.ndarray, targets: np.ndarray, tol: float) -> list[int] | None:
    out = []
    for p in points:
        d = np.linalg.norm(targets - p, axis=1)
        j = int(np.argmin(d))
        if d[j] > tol:
            return None
        out.append(j)
    return out if len(set(out)) == len(out) else None


def _close(a: np.ndarray, b: np.ndarray, scale: float | None = None) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    size = max(np.abs(a).max(initial=0.0), np.abs(b).max(initial=0.0)) if scale is None else scale
    return bool(np.all(np.abs(a - b) <= MIRROR_TOLERANCE * max(size, 1e-300)))


def _coordinate_map(model, bodies: list[int], q: np.ndarray) -> np.ndarray:
    """Signed permutation T on the kept coordinates. A model keeps the same coordinates on
    every body (:attr:`~mountopt.dynamics.assembly.Model.kept`), so coordinate c of body i
    maps onto coordinate c of its image body, which is kept too."""
    kept = list(model.kept)
    n = len(kept)
    t = np.zeros((n, n))
    signs = np.concatenate([np.diag(q), -np.diag(q)])  # rotations: det(Q)·Q = −Q
    for row, full in enumerate(kept):
        body, c = divmod(full, 6)
        t[kept.index(6 * bodies[body] + c), row] = signs[c]
    return t


def _loads_map(loads: list[tuple[np.ndarray, np.ndarray]], t: np.ndarray) -> bool:
    """The force excitations, mapped by T, are the same set up to the sign of each."""
    used: set[int] = set()
    for q_load, amplitude in loads:
        image = t @ q_load
        for j, (other, other_amplitude) in enumerate(loads):
            if j in used or not _same_amplitude(amplitude, other_amplitude):
                continue
            scale = np.abs(other).max(initial=0.0)
            if _close(image, other, scale) or _close(image, -other, scale):
                used.add(j)
                break
        else:
            return False
    return True


def _same_amplitude(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=MIRROR_TOLERANCE, atol=0.0))


def _floor_map(evaluator, mount_perm: list[int], t: np.ndarray) -> bool:
    """Every floor excitation's load vectors and travel times map onto themselves."""
    from ..dynamics import mount_phase_lags

    for case in evaluator.study.floor_excitations:
        delays = mount_phase_lags(evaluator.model, case.wave_direction, case.wave_speed)
        if not _close(delays, delays[mount_perm], np.abs(delays).max(initial=0.0) + 1e-12):
            return False
        local = np.einsum("sab,b->sa", evaluator.layout.axes, case.direction)
        vectors = evaluator.layout.jacobians[:, :3] * local[:, :, None]  # (m, 3, n)
        image = np.einsum("ij,saj->sai", t, vectors)
        target = vectors[mount_perm]
        scale = np.abs(vectors).max(initial=0.0)
        if not (_close(image, target, scale) or _close(image, -target, scale)):
            return False
    return True


def _force_loads(evaluator) -> list[tuple[np.ndarray, np.ndarray]]:
    """Generalised load and amplitude signature of each machine excitation.

    Constant forces: (n,) load and amplitude [N]. Beyond them (unbalances, torques, tables,
    orders, several ranges: :attr:`BatchEvaluator.constant_forces` false) every running
    case's complex unit load with its order and amplitudes over its range's speeds, so that
    a mirror image must map each excitation onto one of the same order and amplitude curve.
    """
    model = evaluator.model
    if evaluator.constant_forces:
        return [
            (model.point_load(e.body, e.point, e.force), np.array([e.amplitude]))
            for e in evaluator.study.excitations
        ]
    return [
        (
            case.excitation.unit_load(model),
            np.concatenate([[case.excitation.order], np.nan_to_num(case.amplitude, nan=-1.0)]),
        )
        for cases, _ in evaluator.running
        for case in cases
    ]


def _point_map(evaluator, t: np.ndarray, q: np.ndarray) -> bool:
    design = evaluator.space.problem.design
    if design.point is None:
        return True
    model = evaluator.model
    body = [b.name for b in model.bodies].index(design.point_body)
    jac = model.point_jacobian(body, np.asarray(design.point, float))  # (3, n)
    return _close(jac @ t, q @ jac)  # T = Tᵀ = T⁻¹ for a reflection


#: The arrays that define a force curve (its points) and a frequency table (every field).
_CURVE_FIELDS = ("deflection", "force_points")
_TABLE_FIELDS = tuple(f.name for f in dataclasses.fields(PropertyTable))


def _same_arrays(a, b, fields: tuple[str, ...]) -> bool:
    """Two optional curves or frequency tables with equal defining arrays (both absent counts)."""
    if a is None or b is None:
        return a is None and b is None
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in fields)


def _candidates_map(space: DesignSpace, candidates, mount_perm: list[int]) -> bool:
    """Mounts s and σ(s) offer the same candidates in the same order, with equal values of
    everything the search reads of them (:class:`~mountopt.batch.candidates.CandidateTables`:
    stiffness, damping, loss factors, dynamic ratio, load rating, price, force curve and
    frequency table). The types written on the mounts are not read by the search and are
    not compared. Equal means bit-equal: the candidates of mirrored mounts are the same
    catalogue entries."""
    names = [[c.name for c in m.candidates] for m in space.mounts]
    arrays = (
        candidates.k,
        candidates.b,
        candidates.eta,
        candidates.dynamic_ratio,
        candidates.load_range,
        candidates.price,
    )
    for s, j in enumerate(mount_perm):
        if names[s] != names[j]:
            return False
        if not all(np.array_equal(a[s], a[j], equal_nan=True) for a in arrays):
            return False
        for store, fields in (
            (candidates.curves, _CURVE_FIELDS),
            (candidates.tables, _TABLE_FIELDS),
        ):
            if not all(
                _same_arrays(store.get((s, t)), store.get((j, t)), fields)
                for t in range(len(names[s]))
            ):
                return False
    return True


def _invariant(evaluator, space, bodies, mount_perm, q) -> bool:
    """The data every objective and constraint reads are invariant under the reflection."""
    model = evaluator.model
    t = _coordinate_map(model, bodies, q)
    layout = evaluator.layout
    for matrix in (layout.mass, layout.c0, layout.b0, layout.h0):
        if not _close(t @ matrix @ t.T, matrix):
            return False
    basis = layout.basis  # (m, 6, n, n)
    image = np.einsum("ij,sajk,lk->sail", t, basis, t)
    if not _close(image, basis[mount_perm]):
        return False
    if not _close(t @ evaluator._gravity, evaluator._gravity):
        return False
    return (
        _candidates_map(space, evaluator.candidates, mount_perm)
        and _loads_map(_force_loads(evaluator), t)
        and _point_map(evaluator, t, q)
        and _floor_map(evaluator, mount_perm, t)
    )


def _reflections(space: DesignSpace, evaluator) -> list[np.ndarray]:
    """Group permutations of the reflections whose data are invariant."""
    model = evaluator.model
    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    positions = np.array([e.position for e in model.elements])
    scale = max(np.ptp(model.cogs, axis=0).max(), np.ptp(positions, axis=0).max(), 1.0)
    tol = 1e-9 * scale
    found = []
    for axis in (a for a in range(3) if a != model.vertical):
        q = np.eye(3)
        q[axis, axis] = -1.0
        bodies = _match(cog + (model.cogs - cog) @ q, model.cogs, tol)
        if bodies is None:
            continue
        elements = _match(cog + (positions - cog) @ q, positions, tol)
        if elements is None:
            continue
        mount_elements = evaluator.mount_elements
        if any(elements[s] not in mount_elements for s in mount_elements):
            continue
        mount_perm = [mount_elements.index(elements[s]) for s in mount_elements]
        if not _invariant(evaluator, space, bodies, mount_perm, q):
            continue
        group_of = {m: g for g, members in enumerate(space.groups) for m in members}
        perm = np.array([group_of[mount_perm[members[0]]] for members in space.groups])
        consistent = all(
            group_of[mount_perm[m]] == perm[g]
            for g, members in enumerate(space.groups)
            for m in members
        )
        if consistent and not np.array_equal(perm, np.arange(len(perm))):
            found.append(perm)
    return found


def mirror_image(assignments: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """The mirrored assignments: group perm[g] takes the choice of group g."""
    image = np.empty_like(assignments)
    image[:, perm] = assignments
    return image


def _outputs(evaluator, choices: np.ndarray) -> list[np.ndarray]:
    """Every quantity the problem's objective and constraints read, per design (mount-order
    free): the responses only where the objective or a response bound uses them."""
    design = evaluator.space.problem.design
    screen = evaluator.screen(choices)  # its operating point is reused by the responses
    out = [
        screen.frequency_hz**2,  # ∝ eigenvalues: round-off relative to the largest
        np.sort(screen.load, axis=1),
        np.sort(screen.compression, axis=1),
        screen.tilt_rad,
    ]
    kind = design.objective
    if kind in ("transmissibility", "displacement") or (
        design.max_transmissibility is not None or design.max_displacement is not None
    ):
        out.extend(evaluator.responses(screen=screen))
    if kind == "floor_force":
        out.append(evaluator.floor_force(screen=screen))
    if kind in ("floor_transmissibility", "floor_motion") or design.max_floor_motion is not None:
        out.extend(evaluator.floor_responses(screen=screen))
    if screen.decoupling is not None:
        out.append(screen.decoupling)
    return out


def mirror_mismatch(evaluator, choices: np.ndarray, perm: np.ndarray) -> float:
    """Largest relative difference between designs and their mirror images [-].

    Evaluates frequencies, static loads and compressions (as sets), tilt, floor force, point
    displacement, floor motion and decoupling of each design and of its image under ``perm``.
    """
    choices = np.atleast_2d(choices)
    both = _outputs(evaluator, np.vstack([choices, mirror_image(choices, perm)]))  # one batch
    worst = 0.0
    for value in both:
        x, y = value[: len(choices)], value[len(choices) :]
        both = np.isfinite(x) & np.isfinite(y)
        if not np.array_equal(np.isfinite(x), np.isfinite(y)):
            return np.inf
        if both.any():
            scale = max(np.abs(x[both]).max(), 1e-300)
            worst = max(worst, float(np.abs(x[both] - y[both]).max() / scale))
    return worst


def group_symmetries(space: DesignSpace, evaluator, samples: int = 8) -> list[np.ndarray]:
    """Permutations of the design's groups induced by mirror symmetries of the model.

    A reflection is kept when the data every objective and constraint reads are invariant
    under it (module docstring) and, as a guard, ``samples`` seeded random assignments agree
    with their mirror images to :data:`MIRROR_TOLERANCE` in every evaluated quantity.

    Parameters
    ----------
    space : DesignSpace
        The design space.
    evaluator : LayoutEvaluator
        Gives the model and excitations at the positions being enumerated.
    samples : int
        Random assignments evaluated with their mirror images per reflection.

    Returns
    -------
    list of numpy.ndarray
        Each a permutation of group indices (the identity is not included).
    """
    rng = np.random.default_rng(0)
    sizes = np.array(space.group_sizes)
    found = []
    for perm in _reflections(space, evaluator):
        trial = rng.integers(0, sizes, size=(samples, len(sizes)))
        if mirror_mismatch(evaluator, trial, perm) <= MIRROR_TOLERANCE:
            found.append(perm)
    # Close under composition (two mirrors give a half turn).
    group = {tuple(range(len(space.groups)))}
    frontier = [tuple(p) for p in found]
    while frontier:
        p = frontier.pop()
        if p in group:
            continue
        group.add(p)
        for other in list(group):
            frontier.append(tuple(np.array(p)[list(other)]))
    return [np.array(p) for p in group if list(p) != list(range(len(space.groups)))]


def is_canonical(assignments: np.ndarray, perms: list[np.ndarray]) -> np.ndarray:
    """True for assignments that are lexicographically smallest in their orbit.

    Parameters
    ----------
    assignments : numpy.ndarray
        Per-group choices, (D, n_groups).
    perms : list of numpy.ndarray
        Group permutations of the symmetry group (identity excluded).
    """
    keep = np.ones(len(assignments), dtype=bool)
    for perm in perms:
        diff = mirror_image(assignments, perm) - assignments
        first = np.argmax(diff != 0, axis=1)
        value = diff[np.arange(len(diff)), first]
        keep &= value >= 0  # the image is not smaller
    return keep
