"""The rigid-body model and the assembly of its mass, stiffness and damping matrices.

C = Σ_s G_sᵀ k_s G_s and B = Σ_s G_sᵀ b_s G_s (eq. 9 with the transformation matrix written
as a Jacobian); M = blockdiag(M_i) (eq. 11–12). Coordinates not kept are held at zero, which
removes their rows and columns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .elements import ElasticElement, point_jacobian
from .mass import RigidBody

__all__ = ["COORDINATES", "Model", "SystemMatrices", "assemble", "element_sum"]

#: Names of the six coordinates of a body at its centre of mass, in order.
COORDINATES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")

STANDARD_GRAVITY = 9.80665  # m/s²


@dataclass(frozen=True)
class Model:
    """Rigid bodies joined by elastic elements, standing on elastic mounts.

    Parameters
    ----------
    bodies : tuple of RigidBody
        The bodies, in coordinate order.
    elements : tuple of ElasticElement
        Joints (body to body) and mounts (body to floor).
    dofs : tuple of str
        Coordinates kept at every body's centre of mass, a subset of :data:`COORDINATES`;
        the others are held at zero.
    vertical : int
        Index of the vertical global axis (0 = x, 1 = y, 2 = z); gravity acts towards −vertical.
    gravity : float
        Gravitational acceleration [m/s²].
    """

    bodies: tuple[RigidBody, ...]
    elements: tuple[ElasticElement, ...]
    dofs: tuple[str, ...] = COORDINATES
    vertical: int = 1
    gravity: float = STANDARD_GRAVITY
    _kept: np.ndarray = field(init=False, repr=False, compare=False)
    _jacobians: np.ndarray | None = field(init=False, repr=False, compare=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "elements", tuple(self.elements))
        object.__setattr__(self, "dofs", tuple(self.dofs))
        unknown = set(self.dofs) - set(COORDINATES)
        if unknown or not self.dofs or len(set(self.dofs)) != len(self.dofs):
            raise ValueError(f"dofs must be distinct names from {COORDINATES}, got {self.dofs}")
        per_body = [COORDINATES.index(d) for d in COORDINATES if d in self.dofs]
        kept = np.array([6 * i + j for i in range(len(self.bodies)) for j in per_body])
        object.__setattr__(self, "_kept", kept)
        for element in self.elements:
            for body in (element.first_body, element.second_body):
                if body is not None and not 0 <= body < len(self.bodies):
                    raise ValueError(f"element {element.name!r} refers to body index {body}")

    @property
    def kept(self) -> np.ndarray:
        """Indices of the kept coordinates among all 6N [-]."""
        return self._kept

    @property
    def n_dofs(self) -> int:
        """Number of kept coordinates n."""
        return len(self._kept)

    @property
    def cogs(self) -> np.ndarray:
        """Centres of mass, shape (N, 3) [m]."""
        return np.array([b.cog for b in self.bodies])

    @property
    def mounts(self) -> tuple[ElasticElement, ...]:
        """Elements whose second end is the floor."""
        return tuple(e for e in self.elements if e.is_mount)

    @property
    def coordinate_labels(self) -> tuple[str, ...]:
        """``body.coordinate`` label of each kept coordinate."""
        labels = [f"{b.name}.{c}" for b in self.bodies for c in COORDINATES]
        return tuple(labels[i] for i in self._kept)

    def element_jacobian(self, element: ElasticElement) -> np.ndarray:
        """Local deformation of an element per kept coordinate, shape (6, n)."""
        return element.local_jacobian(self.cogs)[:, self._kept]

    @property
    def element_jacobians(self) -> np.ndarray:
        """G_s of every element stacked, shape (n_elements, 6, n), computed once.

        Rows 0–2 of each are the translational deformation R_s (u_i(P_s) − u_j(P_s)), rows
        3–5 the relative rotation R_s (φ_i − φ_j) (see :meth:`ElasticElement.local_jacobian`).
        """
        if self._jacobians is None:
            object.__setattr__(self, "_jacobians", self._stack_jacobians())
        return self._jacobians

    def _stack_jacobians(self) -> np.ndarray:
        n_elements, n_bodies = len(self.elements), len(self.bodies)
        full = np.zeros((n_elements, 6, 6 * n_bodies))
        if n_elements == 0:
            return full[:, :, self._kept]
        axes = np.array([e.axes for e in self.elements])
        positions = np.array([e.position for e in self.elements])
        cogs = self.cogs
        three = np.arange(3)
        for end, sign in (("first_body", 1.0), ("second_body", -1.0)):
            which = np.array([getattr(e, end) is not None for e in self.elements])
            if not which.any():
                continue
            rows = np.flatnonzero(which)
            body = np.array([getattr(self.elements[i], end) for i in rows])
            r = positions[rows] - cogs[body]
            skew_r = np.zeros((len(rows), 3, 3))
            skew_r[:, 0, 1], skew_r[:, 0, 2] = -r[:, 2], r[:, 1]
            skew_r[:, 1, 0], skew_r[:, 1, 2] = r[:, 2], -r[:, 0]
            skew_r[:, 2, 0], skew_r[:, 2, 1] = -r[:, 1], r[:, 0]
            translation = 6 * body[:, None] + three  # columns of x, y, z
            rotation = translation + 3  # columns of rx, ry, rz
            e_idx = rows[:, None, None]
            full[e_idx, three[None, :, None], translation[:, None, :]] += sign * axes[rows]
            full[e_idx, three[None, :, None], rotation[:, None, :]] += -sign * axes[rows] @ skew_r
            full[e_idx, 3 + three[None, :, None], rotation[:, None, :]] += sign * axes[rows]
        return full[:, :, self._kept]

    def point_jacobian(self, body: int, point: np.ndarray) -> np.ndarray:
        """Global displacement of a point of a body per kept coordinate, shape (3, n) (eq. 30)."""
        full = np.zeros((3, 6 * len(self.bodies)))
        full[:, 6 * body : 6 * body + 6] = point_jacobian(point, self.bodies[body].cog)
        return full[:, self._kept]

    def point_load(self, body: int, point: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Generalised force of a force applied at a point of a body, shape (n,) [N, N m]."""
        return self.point_jacobian(body, point).T @ np.asarray(force, dtype=float)

    def gravity_load(self) -> np.ndarray:
        """Generalised gravity load on the kept coordinates, shape (n,) [N]."""
        full = np.zeros(6 * len(self.bodies))
        for i, body in enumerate(self.bodies):
            full[6 * i + self.vertical] = -body.mass * self.gravity
        return full[self._kept]

    def mass_matrix(self) -> np.ndarray:
        """Mass matrix M on the kept coordinates, shape (n, n) [kg, kg m²] (eq. 11–12)."""
        full = np.zeros((6 * len(self.bodies),) * 2)
        for i, body in enumerate(self.bodies):
            full[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = body.mass_matrix
        return full[np.ix_(self._kept, self._kept)]


@dataclass(frozen=True)
class SystemMatrices:
    """Mass, stiffness and damping matrices of a model, on its kept coordinates.

    Attributes
    ----------
    mass : numpy.ndarray
        M [kg, kg m²].
    stiffness : numpy.ndarray
        C [N/m, N/rad, N m/rad].
    damping : numpy.ndarray
        Viscous damping B [N s/m, ...].
    hysteretic : numpy.ndarray
        Imaginary part of the complex stiffness, Σ G_sᵀ η_s k_s G_s over the translational and
        rotational stiffness; the dynamic stiffness is C + iH − Ω²M + iΩB. Zero unless an
        element has a loss factor.
    """

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    hysteretic: np.ndarray

    def dynamic_stiffness(self, omega: float) -> np.ndarray:
        """Z(Ω) = C + iH − Ω²M + iΩB [N/m], Ω in [rad/s]; its inverse is the receptance."""
        return (
            self.stiffness + 1j * self.hysteretic - omega**2 * self.mass + 1j * omega * self.damping
        )


def element_sum(model: Model, values: np.ndarray) -> np.ndarray:
    """Σ_s G_sᵀ diag(values_s) G_s over the model's elements, symmetrised.

    Parameters
    ----------
    model : Model
        The model (its element Jacobians G_s).
    values : numpy.ndarray
        Per-element diagonals along the local axes, (n_elements, 6) [N/m, N m/rad, ...].

    Returns
    -------
    numpy.ndarray
        (n, n) on the kept coordinates, in the units of ``values``.
    """
    jac = model.element_jacobians
    if not np.any(values):
        return np.zeros((model.n_dofs, model.n_dofs))
    flat = jac.reshape(-1, model.n_dofs)
    total = (flat * values.reshape(-1, 1)).T @ flat
    return 0.5 * (total + total.T)


def assemble(model: Model) -> SystemMatrices:
    """Assemble M, C, B and the hysteretic matrix H of a model (eq. 9–12).

    Parameters
    ----------
    model : Model
        The model.

    Returns
    -------
    SystemMatrices
        The matrices on the model's kept coordinates.
    """
    elements = model.elements
    stiffness = np.array([e.stiffness6 for e in elements]).reshape(-1, 6)
    damping = np.array([e.damping6 for e in elements]).reshape(-1, 6)
    loss = np.array([e.loss_factor6 for e in elements]).reshape(-1, 6) * stiffness
    matrices = SystemMatrices(
        mass=model.mass_matrix(),
        stiffness=element_sum(model, stiffness),
        damping=element_sum(model, damping),
        hysteretic=element_sum(model, loss),
    )
    for name in ("mass", "stiffness", "damping", "hysteretic"):
        if not np.all(np.isfinite(getattr(matrices, name))):
            culprits = (
                [
                    e.name
                    for e in elements
                    if not np.all(
                        np.isfinite(
                            model.element_jacobians[elements.index(e)].T
                            @ (
                                np.concatenate([e.stiffness6, e.damping6])[:6, None]
                                * model.element_jacobians[elements.index(e)]
                            )
                        )
                    )
                ]
                if name != "mass"
                else []
            )
            raise ValueError(
                f"the assembled {name} matrix overflows (values beyond 1.8e308)"
                + (
                    f"; elements {', '.join(culprits)} are too stiff for their lever arms"
                    if culprits
                    else ""
                )
                + ": use realistic values"
            )
    return matrices
