"""Free motions found from the structure of the model, before any solve.

A free motion (a rigid-body or mechanism mode) is a motion δ ≠ 0 with C δ = 0: the mounts
and joints do not restrain it. Deciding that from the eigenvalues, as ω² ≤ tol · max ω², fails
when a small, stiff part raises the top frequency (a 10 g sensor on 10¹⁰ N/m joints makes a
skid's 3.5 Hz mode look like 0 Hz). It is decided here from the structure instead:

1. **Connected groups.** Bodies joined by joints with any non-zero stiffness form a group.
2. **Motions the joints leave free**, per group: the null space of the joints' stiffness on
   the group's coordinates (its rigid-body motions, and any mechanism of the joints). The
   joints' stiffness is scaled per coordinate, S C_J S with S = diag(C_J)^(-1/2) (each
   diagonal entry is a sum of non-negative terms, so it carries no cancellation): a joint of
   10¹² N/m and one of 10⁻² N/m then weigh alike, and the rank does not depend on their ratio.
3. **Mounts on those motions**: K = Nᵀ C_M N (N the motions of step 2, C_M the mounts'
   stiffness), scaled per motion by its own diagonal. A diagonal entry may cancel (a mount on
   the axis of a rotation); it is compared with the same sum taken without cancellation,
   τ_i = Σ_s Σ_a k_sa (|G_s,a| · |N_i|)², and counts as zero below ρ τ_i (ρ = 1e-24, far
   above the round-off ε² τ ≈ 1e-32 τ of the computed entry and far below any genuine
   restraint). The rank is read from the singular values of the square-root factor
   A (AᵀA = K, rows √k_sa (G_s N)_a), not from the eigenvalues of K: σ = √λ separates a
   genuine restraint from round-off by eight decades where λ would leave two. The motions
   whose scaled singular value is below ``SCALED_TOL`` are free.

Since C = C_J + C_M with both parts positive semi-definite, C δ = 0 exactly when C_J δ = 0 and
C_M δ = 0, and each mount touches one group: the groups' free motions together span the null
space of C. Masses and inertias do not enter, so a part of 1e-9 kg m² cannot turn a real mode
into a free motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .assembly import COORDINATES, Model
from .modes import UndampedModes, _normalise_sign, undamped_modes

__all__ = [
    "SCALED_TOL",
    "FreeMotions",
    "connected_groups",
    "describe_motion",
    "free_motion_basis",
    "free_motions_by_pattern",
    "free_motions_of",
    "joint_motions",
    "solve_on_complement",
    "undamped_modes_with_free",
]

#: Singular value of the column-scaled square-root factor below which a motion counts as
#: unrestrained [-] (σ² is the scaled stiffness). Free motions give σ ≈ 1e-16; the random
#: layouts of the tests, with stiffnesses 10⁻² to 10¹² mixed on one mount, give σ ≥ 3e-7; a
#: restraint this weak would need, e.g., three mounts within 10⁻¹⁰ of the lever arm of a line.
SCALED_TOL = 1e-10
#: Fraction of the cancellation-free reference below which a diagonal entry is zero [-].
CANCELLATION_RHO = 1e-24


@dataclass(frozen=True)
class FreeMotions:
    """The motions that the mounts and joints leave unrestrained.

    Attributes
    ----------
    vectors : numpy.ndarray
        A basis of the free motions as columns, on the kept coordinates, each of unit length,
        shape (n, k) [m, rad]. k = 0 when the model is fully supported.
    groups : tuple of tuple of int
        Body indices of each connected group (bodies joined by joints).
    descriptions : tuple of str
        Per free motion, what it is: ``"translation along y of body 'box'"``.
    """

    vectors: np.ndarray
    groups: tuple[tuple[int, ...], ...]
    descriptions: tuple[str, ...]

    @property
    def count(self) -> int:
        """Number of independent free motions k [-]."""
        return self.vectors.shape[1]

    def loaded_by(self, load: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
        """Indices of the free motions a generalised force does work on.

        Parameters
        ----------
        load : numpy.ndarray
            Generalised force, shape (n,) [N, N m].
        rtol : float
            Relative to ‖load‖ [-].
        """
        if self.count == 0:
            return np.zeros(0, dtype=int)
        work = np.abs(self.vectors.T @ load)
        return np.flatnonzero(work > rtol * max(np.linalg.norm(load), 1e-300))


def connected_groups(model: Model, stiffness6: np.ndarray | None = None) -> list[list[int]]:
    """Bodies joined by joints with any non-zero stiffness, as lists of body indices.

    Parameters
    ----------
    model : Model
        The model.
    stiffness6 : numpy.ndarray, optional
        Per element (k_x, k_y, k_z, k_rx, k_ry, k_rz) on its local axes, shape
        (n_elements, 6) [N/m, N m/rad]; the model's own values by default.
    """
    stiffness6 = _stiffness6(model, stiffness6)
    parent = list(range(len(model.bodies)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for e, k in zip(model.elements, stiffness6, strict=True):
        if e.second_body is not None and np.any(k != 0.0):
            parent[root(e.first_body)] = root(e.second_body)
    groups: dict[int, list[int]] = {}
    for i in range(len(model.bodies)):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def _stiffness6(model: Model, stiffness6: np.ndarray | None) -> np.ndarray:
    if stiffness6 is None:
        return np.array([e.stiffness6 for e in model.elements], dtype=float).reshape(-1, 6)
    return np.asarray(stiffness6, dtype=float).reshape(len(model.elements), 6)


def _scaled_null_space(factor: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Null space of K = AᵀA from its square-root factor A, scaled per column.

    The columns of A are scaled to unit length (or by (ρ · reference)^(-1/2) where the
    computed length is below that floor, a sign of cancellation), and the rank is read from
    the singular values of the scaled A, not from the eigenvalues of K: σ = √λ keeps genuine
    restraints 10⁻²–10¹² apart near 1e-7 while free motions sit at ε ≈ 1e-16. Columns with a
    zero reference are free outright. Returns the null vectors unscaled, shape (m, k).
    """
    m = factor.shape[1]
    touched = reference > 0.0
    free_outright = np.eye(m)[:, ~touched]
    idx = np.flatnonzero(touched)
    if len(idx) == 0:
        return free_outright
    length2 = np.einsum("ri,ri->i", factor[:, idx], factor[:, idx])
    scale = 1.0 / np.sqrt(np.maximum(length2, CANCELLATION_RHO * reference[idx]))
    scaled = factor[:, idx] * scale[None, :]
    _, sigma, vt = np.linalg.svd(scaled, full_matrices=True)
    rank = int(np.sum(sigma > SCALED_TOL))
    null = vt[rank:].T
    out = np.zeros((m, null.shape[1]))
    out[idx] = scale[:, None] * null
    return np.hstack([free_outright, out])


def _root_factor(jac: np.ndarray, k: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """A with AᵀA = Σ_s (G_s N)ᵀ diag(k_s) (G_s N): rows √k_sa (G_s N)_a, shape (6E, m)."""
    projected = jac @ basis  # (E, 6, m)
    return (np.sqrt(k)[:, :, None] * projected).reshape(-1, basis.shape[1])


def _element_reference(jac: np.ndarray, k: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """τ_i = Σ_s Σ_a k_sa (|G_s,a| · |N_i|)², the stiffness on N_i without cancellation."""
    bound = np.abs(jac) @ np.abs(basis)  # (E, 6, m)
    return np.einsum("sa,sai->i", k, bound**2)


def free_motion_basis(
    jacobians: np.ndarray,
    stiffness6: np.ndarray,
    is_mount: np.ndarray,
    groups: list[list[int]],
    body_columns: list[np.ndarray],
) -> np.ndarray:
    """Free motions from element Jacobians and stiffnesses: the array form for batch engines.

    Parameters
    ----------
    jacobians : numpy.ndarray
        G_s of every element, shape (n_elements, 6, n) (:attr:`Model.element_jacobians`).
    stiffness6 : numpy.ndarray
        Per element local stiffness (3 translational, 3 rotational), shape (n_elements, 6).
    is_mount : numpy.ndarray
        Per element, True for a mount (second end on the floor), shape (n_elements,).
    groups : list of list of int
        Connected groups of bodies (:func:`connected_groups` for these stiffnesses).
    body_columns : list of numpy.ndarray
        Per body, the indices of its kept coordinates among the n.

    Returns
    -------
    numpy.ndarray
        Free motions as unit columns, shape (n, k); k = 0 when fully supported.
    """
    n = jacobians.shape[2]
    k6 = np.asarray(stiffness6, dtype=float)
    active = np.any(k6 != 0.0, axis=1)
    is_mount = np.asarray(is_mount, dtype=bool)
    found = []
    for group in groups:
        cols = np.concatenate([body_columns[b] for b in group])
        # Elements touching this group: every Jacobian column outside it is zero for them.
        touches = np.any(jacobians[:, :, cols] != 0.0, axis=(1, 2)) & active
        joints = np.flatnonzero(touches & ~is_mount)
        mounts = np.flatnonzero(touches & is_mount)
        basis = _joint_null_space(jacobians[np.ix_(joints, np.arange(6), cols)], k6[joints])
        if basis.shape[1] == 0:
            continue
        jac_m = jacobians[np.ix_(mounts, np.arange(6), cols)]
        k_m = k6[mounts]
        free = basis @ _scaled_null_space(
            _root_factor(jac_m, k_m, basis), _element_reference(jac_m, k_m, basis)
        )
        if free.shape[1]:
            full = np.zeros((n, free.shape[1]))
            full[cols] = free
            found.append(full)
    if not found:
        return np.zeros((n, 0))
    vectors = np.hstack(found)
    return vectors / np.linalg.norm(vectors, axis=0)


def _joint_null_space(jac_j: np.ndarray, k_j: np.ndarray, pure: bool = True) -> np.ndarray:
    """What the joints of one group leave undeformed, (m_g, m); as pure (echelon) motions,
    so that scaling them per column is meaningful, unless ``pure`` is False."""
    identity = np.eye(jac_j.shape[2])
    basis = _scaled_null_space(
        _root_factor(jac_j, k_j, identity), _element_reference(jac_j, k_j, identity)
    )
    return _echelon(basis) if pure else basis


def joint_motions(model: Model) -> np.ndarray:
    """The motions that leave every joint undeformed: the null space of the joints' C_J.

    Found per connected group as in step 2 of the module notes (scaled per coordinate, so the
    rank does not depend on how stiff the joints are): the group's rigid-body motions and any
    mechanism of its joints. Bodies without joints contribute their own six motions.

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    numpy.ndarray
        T, shape (n, m), with orthonormal columns [m, rad] and C_J T = 0.
    """
    k6 = _stiffness6(model, None)
    jacobians = model.element_jacobians
    is_joint = np.array([not e.is_mount for e in model.elements], dtype=bool)
    active = np.any(k6 != 0.0, axis=1) & is_joint
    columns = _body_columns(model)
    found = []
    for group in connected_groups(model, k6):
        cols = np.concatenate([columns[b] for b in group])
        touches = np.any(jacobians[:, :, cols] != 0.0, axis=(1, 2)) & active
        joints = np.flatnonzero(touches)
        basis = _joint_null_space(
            jacobians[np.ix_(joints, np.arange(6), cols)], k6[joints], pure=False
        )
        full = np.zeros((model.n_dofs, basis.shape[1]))
        full[cols] = basis
        found.append(full)
    vectors = np.hstack(found) if found else np.zeros((model.n_dofs, 0))
    return scipy.linalg.orth(vectors) if vectors.shape[1] else vectors


def _body_columns(model: Model) -> list[np.ndarray]:
    per_body = len(model.dofs)
    return [np.arange(i * per_body, (i + 1) * per_body) for i in range(len(model.bodies))]


def describe_motion(model: Model, mass: np.ndarray, vector: np.ndarray) -> str:
    """What a motion is: ``"rotation about x of body 'box'"`` or ``"translation along y ..."``.

    The body is the one with the largest kinetic energy in the motion; the motion is a
    rotation when that body turns (‖φ‖ > 1e-8 ‖u‖ per metre: a point 10⁸ m away would be
    needed to make a translation look like that), about its largest rotation component.

    Parameters
    ----------
    model : Model
        The model.
    mass : numpy.ndarray
        M, shape (n, n).
    vector : numpy.ndarray
        The motion, shape (n,).
    """
    energy = vector * (mass @ vector)
    per_body = len(model.dofs)
    body = int(np.argmax(energy.reshape(len(model.bodies), per_body).sum(axis=1)))
    own = dict(zip(model.dofs, vector[body * per_body : (body + 1) * per_body], strict=True))
    rotation = {c: abs(v) for c, v in own.items() if c in COORDINATES[3:]}
    translation = {c: abs(v) for c, v in own.items() if c in COORDINATES[:3]}
    name = model.bodies[body].name
    if rotation and max(rotation.values()) > 1e-8 * max(translation.values(), default=0.0):
        axis = max(rotation, key=rotation.__getitem__)
        return f"rotation about {axis[1]} of body {name!r}"
    axis = max(translation, key=translation.__getitem__)
    return f"translation along {axis} of body {name!r}"


def free_motions_of(model: Model, stiffness6: np.ndarray | None = None) -> FreeMotions:
    """The free motions of a model, found from its structure (see the module notes).

    Parameters
    ----------
    model : Model
        The model.
    stiffness6 : numpy.ndarray, optional
        Per element local stiffness, shape (n_elements, 6) [N/m, N m/rad]; the model's own
        by default (a batch engine passes each design's values).

    Returns
    -------
    FreeMotions
        The free motions, their groups and descriptions.
    """
    k6 = _stiffness6(model, stiffness6)
    groups = connected_groups(model, k6)
    vectors = free_motion_basis(
        model.element_jacobians,
        k6,
        np.array([e.is_mount for e in model.elements], dtype=bool),
        groups,
        _body_columns(model),
    )
    if vectors.shape[1]:
        vectors = _echelon(vectors)
        vectors = vectors / np.linalg.norm(vectors, axis=0)
    mass = model.mass_matrix()
    descriptions = tuple(describe_motion(model, mass, v) for v in vectors.T)
    return FreeMotions(vectors, tuple(tuple(g) for g in groups), descriptions)


def _echelon(basis: np.ndarray) -> np.ndarray:
    """The same span with each column 1 at one pivot coordinate and 0 at the others.

    Coordinates are chosen by a QR with column pivoting of Nᵀ, so N[pivots] is well
    conditioned; N (N[pivots])⁻¹ then holds pure motions: a free translation along x reads as
    x, a joint mechanism of a sensor moves the sensor only.
    """
    if basis.shape[1] == 0:
        return basis
    _, _, pivots = scipy.linalg.qr(basis.T, pivoting=True, mode="economic")
    chosen = pivots[: basis.shape[1]]
    return scipy.linalg.solve(basis[chosen].T, basis.T).T


def undamped_modes_with_free(
    mass: np.ndarray, stiffness: np.ndarray, free: np.ndarray
) -> UndampedModes:
    """Undamped modes with the known free motions at exactly 0 rad/s.

    In the mass-scaled coordinates y = Lᵀ δ (M = L Lᵀ) the problem is the standard symmetric
    one L⁻¹ C L⁻ᵀ y = ω² y. The free motions Lᵀ F are orthonormalised by a QR (not through
    the Gram matrix FᵀMF, which squares the spread of the masses: at 10¹² kg with 10⁻⁹ kg m²
    its computed eigenvalues came out negative and the shapes nan), and the problem is solved
    on their orthogonal complement Q there: Qᵀ L⁻¹ C L⁻ᵀ Q z = ω² z, with no projected mass
    matrix to lose its definiteness (Qᵀ M Q in the original coordinates did, at 10¹⁰ kg with
    10⁻⁷ kg m²). Since C F = 0 the two sets together are the modes of C φ = ω² M φ, the shapes
    δ = L⁻ᵀ y are mass-normalised, and no genuine frequency is mistaken for a free one.

    Parameters
    ----------
    mass, stiffness : numpy.ndarray
        M and C, shape (n, n).
    free : numpy.ndarray
        Free motions as columns, shape (n, k) (:attr:`FreeMotions.vectors`).

    Returns
    -------
    UndampedModes
        The k free motions first (ω = 0), then the others ascending.
    """
    k = free.shape[1]
    if k == 0:
        return undamped_modes(mass, stiffness)
    factor = np.linalg.cholesky(mass)  # lower: M = L Lᵀ
    y_free, _ = np.linalg.qr(factor.T @ free)  # orthonormal basis of Lᵀ F, (n, k)
    complement = scipy.linalg.null_space(y_free.T)  # (n, n − k), orthonormal

    def to_delta(y: np.ndarray) -> np.ndarray:  # δ = L⁻ᵀ y
        return scipy.linalg.solve_triangular(factor, y, lower=True, trans="T")

    omega = np.zeros(mass.shape[0])
    shapes = np.empty_like(mass, dtype=float)
    shapes[:, :k] = to_delta(y_free)
    if complement.shape[1]:
        half = scipy.linalg.solve_triangular(factor, stiffness, lower=True)  # L⁻¹ C
        scaled = scipy.linalg.solve_triangular(factor, half.T, lower=True)  # L⁻¹ C L⁻ᵀ
        reduced = complement.T @ (0.5 * (scaled + scaled.T)) @ complement
        values, vectors = scipy.linalg.eigh(reduced)
        omega[k:] = np.sqrt(np.where(values > 0.0, values, 0.0))
        shapes[:, k:] = to_delta(complement @ vectors)
    return UndampedModes(omega=omega, shapes=_normalise_sign(shapes))


def free_motions_by_pattern(
    model: Model, stiffness6: np.ndarray
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Free motions of many designs of one layout, computed once per zero pattern.

    Whether a motion is free depends on which stiffness entries are non-zero, not on their
    size (see the module notes), so designs that share a pattern share their free motions.

    Parameters
    ----------
    model : Model
        The layout (its element Jacobians are used).
    stiffness6 : numpy.ndarray
        Per design and element, local stiffness, shape (D, n_elements, 6) [N/m, N m/rad].

    Returns
    -------
    tuple
        ``pattern`` (D,) index of each design's pattern, and ``bases``: per pattern, the free
        motions as columns, shape (n, k).
    """
    k6 = np.asarray(stiffness6, dtype=float)
    nonzero = (k6 != 0.0).reshape(len(k6), -1)
    patterns, pattern = np.unique(nonzero, axis=0, return_inverse=True)
    bases = [
        free_motions_of(model, patterns[p].reshape(-1, 6).astype(float)).vectors
        for p in range(len(patterns))
    ]
    return pattern.reshape(-1), bases


def solve_on_complement(stiffness: np.ndarray, load: np.ndarray, free: np.ndarray) -> np.ndarray:
    """C δ = F for a stack of designs that share their free motions F (Fᵀ F = 0 assumed).

    δ = Q (Qᵀ C Q)⁻¹ Qᵀ F with Q an orthonormal basis of the complement of F; C is symmetric,
    so its range is that complement and δ solves C δ = F exactly when F does no work on a
    free motion (check with :meth:`FreeMotions.loaded_by` first).

    Parameters
    ----------
    stiffness : numpy.ndarray
        C of each design, shape (D, n, n).
    load : numpy.ndarray
        F, shape (n,).
    free : numpy.ndarray
        Free motions, shape (n, k).

    Returns
    -------
    numpy.ndarray
        δ, shape (D, n).
    """
    rhs = np.broadcast_to(np.asarray(load, dtype=float), stiffness.shape[:2])
    if free.shape[1] == 0:
        return np.linalg.solve(stiffness, rhs[..., None])[..., 0]
    q = scipy.linalg.null_space(free.T)
    reduced = q.T @ stiffness @ q
    return np.linalg.solve(reduced, (rhs @ q)[..., None])[..., 0] @ q.T
