"""Mount inclination: the rotation of a mount's local axes about an axis, and its inverse use.

A mount tilted by θ about a unit axis a has local axes R(θ) = R₀ Rot(a, θ)ᵀ: each local axis
(a row of R₀, in global coordinates) is turned by Rodrigues' rotation
Rot(a, θ) = cos θ E + sin θ [a]× + (1 − cos θ) a aᵀ.
"""

from __future__ import annotations

import numpy as np

from .elements import skew

__all__ = ["rotation_about", "tilted_axes"]


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix Rot(a, θ) turning vectors by `angle` about `axis` (right-hand rule).

    Parameters
    ----------
    axis : numpy.ndarray
        Axis of rotation, shape (3,), non-zero [-].
    angle : float
        θ [rad].

    Returns
    -------
    numpy.ndarray
        Shape (3, 3), orthonormal, determinant 1.
    """
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    c, s = np.cos(angle), np.sin(angle)
    return c * np.eye(3) + s * skew(a) + (1.0 - c) * np.outer(a, a)


def tilted_axes(axes: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Local axes of a mount tilted by `angle` about `axis`: R₀ Rot(a, θ)ᵀ.

    Parameters
    ----------
    axes : numpy.ndarray
        R₀, rows = local x, y, z in global coordinates, shape (3, 3) [-].
    axis : numpy.ndarray
        Tilt axis in global coordinates [-].
    angle : float
        Tilt angle [rad].

    Returns
    -------
    numpy.ndarray
        Shape (3, 3), rows the turned local axes.
    """
    return np.asarray(axes, dtype=float) @ rotation_about(axis, angle).T
