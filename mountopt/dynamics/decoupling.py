"""Decoupling of the suspension: kinetic-energy distribution, elastic centre and axes,
torque-roll axis.

- KED: the share of mode r's kinetic energy in coordinate j, E_jr = φ_jr (M φ_r)_j / φ_rᵀMφ_r
  (:func:`mountopt.dynamics.kinetic_energy_shares`); a mode is decoupled when one coordinate
  holds (nearly) all of it. Two figures: **machine-level** (:func:`machine_ked`), the KED of
  the rigid motion of the whole machine about its centre of gravity that fits the mode best in
  the mass metric, the six coordinates a decoupling engineer reads; and **per body**
  (:func:`ked_by_coordinate`), each body's shares about its own centre of mass summed per
  coordinate name. For a single body they are the same; for a multi-body machine only the
  first reads a pitch of the whole machine as a pitch.
- Elastic centre: the point where a force on the (rigidly joined) machine gives pure
  translation of the mount system. With the mounts' 6×6 stiffness K about a reference O and
  Q = K⁻¹, a force F at O + r rotates the machine by Q_rt F + Q_rr (r × F); zero for every F
  needs [r]× = −Q_rr⁻¹ Q_rt. That matrix is skew exactly when an elastic centre exists; its
  skew part gives r, and the relative size of its symmetric part is the residual coupling.
- Elastic (principal) axes: eigenvectors of the translational stiffness of the mounts.
- Torque-roll axis: a torque about the unit axis a makes a free rigid body turn about the
  direction I⁻¹ a through its centre of gravity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Model
from .elements import point_jacobian

__all__ = [
    "ElasticCentre",
    "MachineKed",
    "elastic_centre",
    "ked_by_coordinate",
    "machine_ked",
    "rigid_motion_basis",
    "suspension_count",
    "torque_roll_axis",
    "worst_decoupling",
]


@dataclass(frozen=True)
class ElasticCentre:
    """Elastic centre and principal elastic axes of a model's mounts.

    Attributes
    ----------
    point : numpy.ndarray
        The elastic centre [m], global axes.
    residual_coupling : float
        ‖sym(−Q_rr⁻¹Q_rt)‖ / ‖−Q_rr⁻¹Q_rt‖ [-]: 0 when a true elastic centre exists.
    axes : numpy.ndarray
        Rows: principal directions of the mounts' translational stiffness [-].
    stiffness : numpy.ndarray
        Translational stiffness along those directions [N/m].
    """

    point: np.ndarray
    residual_coupling: float
    axes: np.ndarray
    stiffness: np.ndarray


def _skew_vector(a: np.ndarray) -> np.ndarray:
    w = 0.5 * (a - a.T)
    return np.array([w[2, 1], w[0, 2], w[1, 0]])


def elastic_centre(model: Model, reference: np.ndarray | None = None) -> ElasticCentre:
    """Elastic centre of the mounts, treating the machine as one rigid body.

    Parameters
    ----------
    model : Model
        The model (only its mounts are used).
    reference : numpy.ndarray, optional
        Reference point O [m]; default: the centre of gravity.

    Returns
    -------
    ElasticCentre
        Point, residual coupling, principal elastic axes.
    """
    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    origin = cog if reference is None else np.asarray(reference, dtype=float)
    k = np.zeros((6, 6))
    for e in model.mounts:
        g = np.zeros((6, 6))
        g[:3] = e.axes @ point_jacobian(e.position, origin)
        g[3:, 3:] = e.axes
        k += g.T @ (e.stiffness6[:, None] * g)
    k = 0.5 * (k + k.T)
    if not np.all(np.isfinite(k)):
        raise ValueError("the mounts' stiffness overflows (values beyond 1.8e308)")
    q = np.linalg.pinv(k)
    a = -np.linalg.pinv(q[3:, 3:]) @ q[3:, :3]  # pinv: a free motion leaves Q singular
    r = _skew_vector(a)
    scale = np.linalg.norm(a)
    residual = float(np.linalg.norm(0.5 * (a + a.T)) / scale) if scale > 0 else 0.0
    values, vectors = np.linalg.eigh(k[:3, :3])
    return ElasticCentre(origin + r, residual, vectors.T, values)


def torque_roll_axis(model: Model, torque_axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Direction of the torque-roll axis and the point it passes through (the CoG).

    Parameters
    ----------
    model : Model
        The model, taken as one rigid body (parallel-axis theorem over its bodies).
    torque_axis : numpy.ndarray
        Axis of the driving torque (crank or spindle) [-].

    Returns
    -------
    tuple of numpy.ndarray
        Unit direction I⁻¹a / |I⁻¹a| [-] and the centre of gravity [m].
    """
    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    inertia = np.zeros((3, 3))
    for b in model.bodies:
        d = b.cog - cog
        inertia += b.inertia + b.mass * (d @ d * np.eye(3) - np.outer(d, d))
    a = np.asarray(torque_axis, dtype=float)
    direction = np.linalg.solve(inertia, a / np.linalg.norm(a))
    direction /= np.linalg.norm(direction)
    if direction @ a < 0:
        direction = -direction
    return direction, cog


def ked_by_coordinate(model: Model, shares: np.ndarray) -> dict[str, np.ndarray]:
    """Kinetic-energy shares summed over bodies per coordinate name.

    Parameters
    ----------
    model : Model
        The model.
    shares : numpy.ndarray
        (n, m) shares per kept coordinate and mode.

    Returns
    -------
    dict
        Coordinate name (x, y, z, rx, ry, rz) → (m,) shares [-].
    """
    names = [label.rsplit(".", 1)[1] for label in model.coordinate_labels]
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(names):
        out[name] = out.get(name, 0.0) + shares[j]
    return out


def rigid_motion_basis(model: Model) -> tuple[np.ndarray, tuple[str, ...]]:
    """Body coordinates of the rigid motions of the whole machine about its centre of gravity.

    A rigid motion q = (u, φ) of the assembly at its CoG C moves body i's centre of mass by
    u + φ × (C_i − C) (eq. 30) and turns it by φ. Columns are the machine coordinates named
    in ``model.dofs``; rows the model's kept coordinates.

    Returns
    -------
    tuple
        T, shape (n, k) [m/m, m/rad, rad/rad], and the k coordinate names.
    """
    masses = np.array([b.mass for b in model.bodies])
    cog = (masses[:, None] * model.cogs).sum(axis=0) / masses.sum()
    full = np.zeros((6 * len(model.bodies), 6))
    for i, body in enumerate(model.bodies):
        full[6 * i : 6 * i + 3] = point_jacobian(body.cog, cog)
        full[6 * i + 3 : 6 * i + 6, 3:] = np.eye(3)
    names = tuple(c for c in ("x", "y", "z", "rx", "ry", "rz") if c in model.dofs)
    columns = [("x", "y", "z", "rx", "ry", "rz").index(c) for c in names]
    return full[np.ix_(model.kept, columns)], names


@dataclass(frozen=True)
class MachineKed:
    """Machine-level kinetic-energy distribution of a set of modes.

    Attributes
    ----------
    names : tuple of str
        Machine coordinates (x, y, z, rx, ry, rz as kept).
    shares : numpy.ndarray
        (..., k, m): share of the fitted rigid motion's kinetic energy per machine coordinate;
        each column sums to 1 (0 where the fit is zero) [-].
    rigid_fit : numpy.ndarray
        (..., m): kinetic energy of the fitted rigid motion over that of the mode, in [0, 1]:
        1 for a mode in which the machine moves as one rigid body [-].
    """

    names: tuple[str, ...]
    shares: np.ndarray
    rigid_fit: np.ndarray

    def by_name(self) -> dict[str, np.ndarray]:
        """Coordinate name → (..., m) shares [-]."""
        return {name: self.shares[..., j, :] for j, name in enumerate(self.names)}


def machine_ked(model: Model, mass: np.ndarray, shapes: np.ndarray) -> MachineKed:
    """KED of each mode read as a rigid motion of the whole machine about its CoG.

    Each mode φ is projected, in the mass metric, onto the best-fitting rigid motion of the
    assembly: q = argmin (φ − Tq)ᵀ M (φ − Tq), i.e. (TᵀMT) q = TᵀMφ, with T from
    :func:`rigid_motion_basis`. M_R = TᵀMT is the mass matrix of the merged rigid body at the
    machine's CoG (mass and inertia by the parallel-axis theorem), and the KED of q is
    E_j = q_j (M_R q)_j / qᵀM_R q, as :func:`mountopt.dynamics.kinetic_energy_shares` gives
    for one body. With rigid joints it equals the KED of the merged body.

    Parameters
    ----------
    model : Model
        The model.
    mass : numpy.ndarray
        M on the kept coordinates, (n, n).
    shapes : numpy.ndarray
        Real mode shapes as columns, (..., n, m) (a stack of designs allowed).

    Returns
    -------
    MachineKed
        Shares per machine coordinate and the rigid fit of each mode.
    """
    basis, names = rigid_motion_basis(model)
    rigid_mass = basis.T @ mass @ basis  # M_R, (k, k)
    projector = np.linalg.solve(rigid_mass, basis.T @ mass)  # (TᵀMT)⁻¹TᵀM, (k, n)
    q = projector @ shapes  # (..., k, m)
    weighted = q * (rigid_mass @ q)
    rigid_energy = weighted.sum(axis=-2)  # qᵀ M_R q, (..., m)
    mode_energy = np.sum(shapes * (mass @ shapes), axis=-2)
    shares = np.divide(
        weighted,
        rigid_energy[..., None, :],
        out=np.zeros_like(weighted),
        where=rigid_energy[..., None, :] > 0.0,
    )
    fit = np.divide(
        rigid_energy, mode_energy, out=np.zeros_like(rigid_energy), where=mode_energy > 0.0
    )
    return MachineKed(names, shares, np.clip(fit, 0.0, 1.0))


def suspension_count(model: Model) -> int:
    """Number of suspension modes: the kept coordinates of the bodies standing on mounts."""
    carrying = {e.first_body for e in model.elements if e.is_mount}
    return len(carrying) * len(model.dofs)


def worst_decoupling(model: Model, mass: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Smallest dominant machine-level KED share over the suspension modes.

    The ``min_decoupling`` constraint and the ``decoupling`` objective read this figure.

    Parameters
    ----------
    model : Model
        The model.
    mass : numpy.ndarray
        M, (n, n).
    shapes : numpy.ndarray
        Mode shapes as columns, ascending by frequency, (..., n, n).

    Returns
    -------
    numpy.ndarray
        (...,) [-].
    """
    n_susp = min(suspension_count(model), shapes.shape[-1])
    ked = machine_ked(model, mass, shapes[..., :n_susp])
    return ked.shares.max(axis=-2).min(axis=-1)
