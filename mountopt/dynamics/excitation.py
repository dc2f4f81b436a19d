"""Excitations a machine really has: forces, rotating unbalance and torques over running speed.

An excitation at running speed s [Hz] acts at the frequency ω = 2π·k·s of its order k, with a
complex generalised load Q(s) = a(s) · q on the model's coordinates:

- a force of fixed unit direction d at a point P: q = J_P(P)ᵀ d (eq. 30 transposed);
- an unbalance m·e rotating about a unit axis a at P: the force m·e·ω² (u cos ωt + v sin ωt),
  u ⟂ a, v = a × u, is Re[m·e·ω² (u − i v) e^{iωt}]: two orthogonal components in quadrature,
  q = J_P(P)ᵀ (u − i v), a(s) = m·e·ω²;
- a moment about a unit axis a on a body: q = the body's rotational coordinates' share of a.

Pure numpy; knows nothing of files.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Model

__all__ = [
    "HarmonicExcitation",
    "moment_load",
    "peak_force",
    "rotating_force_vector",
]

_KINDS = ("force", "unbalance", "torque")


def rotating_force_vector(axis: np.ndarray) -> np.ndarray:
    """Complex amplitude u − i v of a unit force turning about `axis` by the right-hand rule.

    Re[(u − i v) e^{iωt}] = u cos ωt + v sin ωt with v = a × u: at t = 0 the force points
    along u, a quarter period later along v. u is the global axis least aligned with `axis`,
    made perpendicular to it (the phase reference).

    Parameters
    ----------
    axis : numpy.ndarray
        Axis of rotation, shape (3,), non-zero [-].

    Returns
    -------
    numpy.ndarray
        Shape (3,), complex [-]; real and imaginary parts are unit vectors ⟂ `axis`.
    """
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    seed = np.eye(3)[int(np.argmin(np.abs(a)))]
    u = seed - (seed @ a) * a
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return u - 1j * v


def moment_load(model: Model, body: int, moment: np.ndarray) -> np.ndarray:
    """Generalised load of a moment on a body: its rotational coordinates, shape (n,).

    The coordinates are small rotations about global axes at the centre of mass, so a moment
    M does work Mᵀφ; rotations not kept are held at zero and drop out.

    Parameters
    ----------
    model : Model
        The model.
    body : int
        Body index.
    moment : numpy.ndarray
        Moment vector, shape (3,), real or complex [N m].
    """
    moment = np.asarray(moment)
    full = np.zeros(6 * len(model.bodies), dtype=moment.dtype)
    full[6 * body + 3 : 6 * body + 6] = moment
    return full[model.kept]


def peak_force(vector: np.ndarray) -> np.ndarray:
    """Largest magnitude over a cycle of a harmonic vector, max_t |Re(f e^{iωt})|.

    The semi-major axis of the ellipse the vector traces: with p = Re f, q = Im f,
    √(λ_max [[p·p, p·q], [p·q, q·q]]). For a force of one direction it is |f|; for a circular
    rotating force of magnitude A it is A (the Euclidean norm of the complex vector is A√2).

    Parameters
    ----------
    vector : numpy.ndarray
        Complex vectors, shape (..., 3).

    Returns
    -------
    numpy.ndarray
        Shape (...,), same unit as `vector`.
    """
    p, q = vector.real, vector.imag
    pp = np.einsum("...i,...i->...", p, p)
    qq = np.einsum("...i,...i->...", q, q)
    pq = np.einsum("...i,...i->...", p, q)
    half = 0.5 * (pp + qq)
    return np.sqrt(half + np.sqrt(np.maximum(0.25 * (pp - qq) ** 2 + pq * pq, 0.0)))


@dataclass(frozen=True)
class HarmonicExcitation:
    """One excitation of the machine, as the kernel needs it.

    Attributes
    ----------
    name : str
        Name of the excitation.
    kind : {"force", "unbalance", "torque"}
        What acts.
    body : int
        Index of the body it acts on.
    point : numpy.ndarray
        Point of application [m].
    vector : numpy.ndarray
        Complex unit amplitude, shape (3,): the force direction (force), u − i v (unbalance,
        see :func:`rotating_force_vector`) or the moment axis (torque) [-].
    order : float
        Harmonic of the running speed; frequency = order × speed [-].
    amplitude : float or None
        Constant amplitude [N or N m] (force, torque without table).
    table : tuple of numpy.ndarray or None
        (speed [Hz], amplitude [N or N m]) table, PCHIP-interpolated; nan outside it.
    mass_radius : float or None
        Unbalance m·e [kg m]; the amplitude is m·e·ω².
    speed_dependent : bool
        True when responses are read against running speed (unbalance, table, order ≠ 1).
    """

    name: str
    kind: str
    body: int
    point: np.ndarray
    vector: np.ndarray
    order: float = 1.0
    amplitude: float | None = None
    table: tuple[np.ndarray, np.ndarray] | None = None
    mass_radius: float | None = None
    speed_dependent: bool = False

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"kind must be one of {_KINDS}, got {self.kind!r}")
        sources = [self.amplitude is not None, self.table is not None, self.mass_radius is not None]
        if sum(sources) != 1:
            raise ValueError("give exactly one of amplitude, table and mass_radius")
        if (self.mass_radius is not None) != (self.kind == "unbalance"):
            raise ValueError("mass_radius is for an unbalance and an unbalance needs it")

    @property
    def is_moment(self) -> bool:
        """True for a torque (amplitudes in N m, force ratios per N m)."""
        return self.kind == "torque"

    def frequency_hz(self, speed_hz: np.ndarray) -> np.ndarray:
        """Excitation frequency order × speed [Hz]."""
        return self.order * np.asarray(speed_hz, dtype=float)

    def amplitude_at(self, speed_hz: np.ndarray) -> np.ndarray:
        """Amplitude a(s) at running speeds s [N or N m]: constant, m·e·ω², or the table.

        Parameters
        ----------
        speed_hz : numpy.ndarray
            Running speeds [Hz].

        Returns
        -------
        numpy.ndarray
            Same shape; nan outside an amplitude table.
        """
        s = np.asarray(speed_hz, dtype=float)
        if self.mass_radius is not None:
            omega = 2.0 * np.pi * self.frequency_hz(s)
            return self.mass_radius * omega**2
        if self.amplitude is not None:
            return np.full(s.shape, float(self.amplitude))
        from scipy.interpolate import PchipInterpolator

        speed, amp = self.table
        values = np.full(s.shape, np.nan)
        inside = (s >= speed[0]) & (s <= speed[-1])
        values[inside] = np.clip(PchipInterpolator(speed, amp)(s[inside]), 0.0, None)
        return values

    def unit_load(self, model: Model) -> np.ndarray:
        """Generalised load q per unit amplitude, shape (n,), complex [N or N m per unit].

        Parameters
        ----------
        model : Model
            The model.
        """
        if self.is_moment:
            return moment_load(model, self.body, self.vector.astype(complex))
        jac = model.point_jacobian(self.body, self.point)
        return jac.T @ self.vector.astype(complex)
