"""Elastic elements (mounts and joints) and their kinematics.

An element s sits at a point P_s with local axes R_s (rows = local x_s, y_s, z_s in global
coordinates: the direction cosines of eq. 15). Its deformation is
e_s = R_s (u_i(P_s) − u_j(P_s)), the relative displacement of its first end (on body i) against
its second end (body j, or the floor where u = 0), written along its local axes. With eq. (30),
u_i(P) = u_Ci + φ_i × (P − C_i), the deformation is linear in the body coordinates,
e_s = G_s δ, and G_s is the transformation matrix of eq. (13)–(17) written as a Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["ElasticElement", "point_jacobian", "skew"]


def skew(r: np.ndarray) -> np.ndarray:
    """Cross-product matrix [r]×, so that [r]× v = r × v."""
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def point_jacobian(point: np.ndarray, cog: np.ndarray) -> np.ndarray:
    """Displacement of a point of a rigid body from the body's six coordinates.

    u(P) = u_C + φ × (P − C) = [E3 | −[r]×] δ, with r = P − C (eq. 30).

    Parameters
    ----------
    point : numpy.ndarray
        The point P [m], global axes.
    cog : numpy.ndarray
        The body's centre of mass C [m].

    Returns
    -------
    numpy.ndarray
        Shape (3, 6) [m/m, m/rad].
    """
    jac = np.empty((3, 6))
    jac[:, :3] = np.eye(3)
    jac[:, 3:] = -skew(np.asarray(point, dtype=float) - np.asarray(cog, dtype=float))
    return jac


def _vector3(value, name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(3)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr


@dataclass(frozen=True)
class ElasticElement:
    """A linear visco-elastic element between a body and another body or the floor.

    Parameters
    ----------
    name : str
        Name of the element.
    first_body : int
        Index of the body at the element's first end.
    second_body : int or None
        Index of the body at the second end; ``None`` for the floor (a mount).
    position : numpy.ndarray
        The element's point P_s [m], global axes.
    axes : numpy.ndarray
        Rows are the local axes x_s, y_s, z_s in global coordinates, shape (3, 3) [-].
        For a mount, local y is the load axis, pointing from the floor into the machine.
    stiffness : numpy.ndarray
        Translational stiffness along the local axes (k_x, k_y, k_z) [N/m] (eq. 10).
    damping : numpy.ndarray
        Viscous damping along the local axes [N s/m].
    rotational_stiffness : numpy.ndarray
        Rotational stiffness about the local axes [N m/rad].
    rotational_damping : numpy.ndarray
        Rotational viscous damping about the local axes [N m s/rad].
    loss_factor : numpy.ndarray
        Hysteretic loss factor η per local axis [-]: the translational stiffness acts as
        k (1 + iη) in frequency responses.
    rotational_loss_factor : numpy.ndarray or None
        Loss factor of the rotational stiffness about each local axis [-]; None (default)
        means the same as ``loss_factor``, axis by axis: rubber damps rotation as it damps
        translation unless a catalogue says otherwise.
    """

    name: str
    first_body: int
    second_body: int | None
    position: np.ndarray
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))
    stiffness: np.ndarray = field(default_factory=lambda: np.zeros(3))
    damping: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational_stiffness: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational_damping: np.ndarray = field(default_factory=lambda: np.zeros(3))
    loss_factor: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotational_loss_factor: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.rotational_loss_factor is None:
            object.__setattr__(self, "rotational_loss_factor", self.loss_factor)
        for name in (
            "position",
            "stiffness",
            "damping",
            "rotational_stiffness",
            "rotational_damping",
            "loss_factor",
            "rotational_loss_factor",
        ):
            object.__setattr__(self, name, _vector3(getattr(self, name), name))
        axes = np.asarray(self.axes, dtype=float).reshape(3, 3)
        if not np.allclose(axes @ axes.T, np.eye(3), atol=1e-6):
            raise ValueError(f"element {self.name!r}: rows of axes must be orthonormal")
        object.__setattr__(self, "axes", axes)
        if self.second_body is not None and self.second_body == self.first_body:
            raise ValueError(f"element {self.name!r} joins body {self.first_body} to itself")

    @property
    def is_mount(self) -> bool:
        """True for an element whose second end is the floor."""
        return self.second_body is None

    @property
    def stiffness6(self) -> np.ndarray:
        """Diagonal of the 6×6 local stiffness (translational, rotational) [N/m, N m/rad]."""
        return np.concatenate([self.stiffness, self.rotational_stiffness])

    @property
    def loss_factor6(self) -> np.ndarray:
        """Loss factors of the 6×6 local stiffness (translational, rotational) [-]."""
        return np.concatenate([self.loss_factor, self.rotational_loss_factor])

    @property
    def damping6(self) -> np.ndarray:
        """Diagonal of the 6×6 local damping [N s/m, N m s/rad]."""
        return np.concatenate([self.damping, self.rotational_damping])

    def local_jacobian(self, cogs: np.ndarray) -> np.ndarray:
        """Local deformation of the element per body coordinate, all 6N coordinates.

        Rows 0–2: translational deformation e_s = R_s (u_i(P_s) − u_j(P_s)) [m];
        rows 3–5: relative rotation R_s (φ_i − φ_j) [rad].

        Parameters
        ----------
        cogs : numpy.ndarray
            Centres of mass of all bodies, shape (N, 3) [m].

        Returns
        -------
        numpy.ndarray
            Shape (6, 6N).
        """
        n_bodies = len(cogs)
        jac = np.zeros((6, 6 * n_bodies))
        for body, sign in ((self.first_body, 1.0), (self.second_body, -1.0)):
            if body is None:
                continue
            cols = slice(6 * body, 6 * body + 6)
            jac[:3, cols] = sign * self.axes @ point_jacobian(self.position, cogs[body])
            jac[3:, cols.start + 3 : cols.stop] = sign * self.axes
        return jac
