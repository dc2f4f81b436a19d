"""Mounts whose stiffness and damping change with frequency (viscoelastic rubber).

A catalogue table gives, per local axis, the dynamic stiffness and the loss factor (or viscous
damping) at some frequencies; between them each property is interpolated by a shape-preserving
cubic (PCHIP), outside them it is held at the end value (and callers warn). Frequency
responses are then direct solves of Z(Ω) = C(Ω) + iH(Ω) − Ω²M + iΩB(Ω) per frequency: the modal
sum of eq. (28) assumes constant matrices and is not exact here. Modes use each mount's values
at the mode's own frequency, found by fixed-point iteration per mode.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from .assembly import Model, assemble
from .modes import UndampedModes, _normalise_sign

__all__ = [
    "PropertyTable",
    "dynamic_stiffness_stack",
    "modes_at_own_frequency",
    "mount_values_at_own_frequency",
    "own_frequency",
]


@dataclass(frozen=True)
class PropertyTable:
    """Per-axis stiffness and loss factor (or damping) of a mount over frequency.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Table frequencies, strictly increasing [Hz].
    stiffness : numpy.ndarray
        (k, 3) along local x, y, z [N/m].
    loss_factor : numpy.ndarray
        (k, 3) [-]; the type's constant loss factor where the table gives none.
    damping : numpy.ndarray
        (k, 3) [N s/m]; the type's constant damping where the table gives none.
    """

    frequency_hz: np.ndarray
    stiffness: np.ndarray
    loss_factor: np.ndarray
    damping: np.ndarray

    @classmethod
    def from_rows(
        cls,
        frequency_hz,
        stiffness,
        loss_factor=None,
        damping=None,
        constant_loss_factor=(0.0, 0.0, 0.0),
        constant_damping=(0.0, 0.0, 0.0),
    ) -> PropertyTable:
        """Build from table rows.

        A column the table does not give takes the mount type's own constant value at every
        frequency: a type with ``loss_factor = 0.15`` and a table of stiffness rows only keeps
        η = 0.15 (it is not undamped).

        Parameters
        ----------
        frequency_hz : array_like
            (k,) strictly increasing [Hz].
        stiffness : array_like
            (k, 3) [N/m].
        loss_factor, damping : array_like, optional
            (k, 3) rows [-], [N s/m]; None where the table does not give them.
        constant_loss_factor, constant_damping : array_like
            (3,) the type's constant values, used for a missing column [-], [N s/m].
        """
        f = np.asarray(frequency_hz, dtype=float)
        k = np.asarray(stiffness, dtype=float).reshape(len(f), 3)

        def column(rows, constant) -> np.ndarray:
            if rows is None:
                return np.broadcast_to(np.asarray(constant, dtype=float).reshape(3), k.shape).copy()
            return np.asarray(rows, dtype=float).reshape(len(f), 3)

        return cls(
            f, k, column(loss_factor, constant_loss_factor), column(damping, constant_damping)
        )

    def outside(self, frequency_hz: np.ndarray) -> np.ndarray:
        """True where a frequency lies outside the table [Hz]."""
        f = np.asarray(frequency_hz, dtype=float)
        return (f < self.frequency_hz[0]) | (f > self.frequency_hz[-1])

    def at(self, frequency_hz: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Stiffness [N/m], loss factor [-] and damping [N s/m] at frequencies, each (nf, 3)."""
        from scipy.interpolate import PchipInterpolator  # on first use: a costly import

        f = np.clip(
            np.asarray(frequency_hz, dtype=float), self.frequency_hz[0], self.frequency_hz[-1]
        )
        return tuple(
            PchipInterpolator(self.frequency_hz, column, axis=0)(f)
            for column in (self.stiffness, self.loss_factor, self.damping)
        )


def _with_values(model: Model, tables: dict[int, PropertyTable], frequency_hz: float) -> Model:
    elements = list(model.elements)
    for s, table in tables.items():
        k, eta, b = (v[0] for v in table.at(np.array([frequency_hz])))
        elements[s] = replace(elements[s], stiffness=k, loss_factor=eta, damping=b)
    return replace(model, elements=tuple(elements))


def dynamic_stiffness_stack(
    model: Model, tables: dict[int, PropertyTable], omega: np.ndarray
) -> np.ndarray:
    """Z(Ω) = C(Ω) + iH(Ω) − Ω²M + iΩB(Ω) on a grid, with the tabled elements' values at Ω.

    Parameters
    ----------
    model : Model
        The model (tabled elements' own stiffness and damping are ignored).
    tables : dict
        Element index → property table.
    omega : numpy.ndarray
        Angular frequencies, (nf,) [rad/s].

    Returns
    -------
    numpy.ndarray
        (nf, n, n), complex [N/m].
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    elements = list(model.elements)
    for s in tables:
        elements[s] = replace(
            elements[s], stiffness=np.zeros(3), damping=np.zeros(3), loss_factor=np.zeros(3)
        )
    fixed = assemble(replace(model, elements=tuple(elements)))
    w = omega[:, None, None]
    z = (
        (fixed.stiffness + 1j * fixed.hysteretic)[None]
        - w**2 * fixed.mass[None]
        + (1j * w * fixed.damping[None])
    )
    if tables:
        index = list(tables)
        g = model.element_jacobians[index, :3]  # (m, 3, n)
        basis = np.einsum("sai,saj->saij", g, g)
        coeff = np.empty((len(omega), len(index), 3), dtype=complex)
        for j, s in enumerate(index):
            k, eta, b = tables[s].at(omega / (2 * np.pi))
            coeff[:, j] = k * (1 + 1j * eta) + 1j * omega[:, None] * b
        z = z + np.tensordot(coeff, basis, axes=([1, 2], [0, 1]))
    return z


def modes_at_own_frequency(
    model: Model, tables: dict[int, PropertyTable], tol: float = 1e-12, max_iterations: int = 100
) -> tuple[UndampedModes, np.ndarray]:
    """Undamped modes with every tabled mount's stiffness taken at the mode's own frequency.

    For mode r: ω ← ω_r(C(ω)) until the change is below ``tol`` (relative); the shape is that
    of the converged pencil.

    Returns
    -------
    tuple
        The modes (ascending) and the iterations each needed.
    """
    nominal = assemble(model)
    omega0 = np.sqrt(
        np.clip(scipy.linalg.eigh(nominal.stiffness, nominal.mass, eigvals_only=True), 0.0, None)
    )
    n = len(omega0)
    omega = np.empty(n)
    shapes = np.empty((n, n))
    iterations = np.zeros(n, dtype=int)
    for r in range(n):
        last: dict = {}

        def update(w: float, r: int = r, last: dict = last) -> float:
            m = assemble(_with_values(model, tables, w / (2 * np.pi)))
            values, last["vectors"] = scipy.linalg.eigh(m.stiffness, m.mass)
            return float(np.sqrt(max(values[r], 0.0)))

        omega[r], iterations[r] = own_frequency(update, omega0[r], tol, max_iterations)
        shapes[:, r] = last["vectors"][:, r]
    order = np.argsort(omega, kind="stable")
    return UndampedModes(omega[order], _normalise_sign(shapes[:, order])), iterations[order]


def own_frequency(
    update, omega0: float, tol: float = 1e-12, max_iterations: int = 100
) -> tuple[float, int]:
    """Fixed point ω = update(ω): a frequency computed from values taken at itself.

    The one iteration behind every "at its own frequency" of tabled mounts: a mode's
    frequency (:func:`modes_at_own_frequency`) and a mount's own frequency √(k(ω)/m) for its
    damping ratio (:func:`mount_values_at_own_frequency`, eq. 34).

    Parameters
    ----------
    update : callable
        ω [rad/s] → the frequency computed with the values at ω [rad/s].
    omega0 : float
        Start (the frequency with the nominal values) [rad/s].
    tol : float
        Relative change at which the iteration stops [-].
    max_iterations : int
        Iteration limit.

    Returns
    -------
    tuple
        ω [rad/s] and the iterations used.
    """
    w = float(omega0)
    count = 0
    while count < max_iterations:
        count += 1
        new = float(update(w))
        converged = abs(new - w) <= tol * max(new, 1e-300)
        w = new
        if converged:
            break
    return w, count


def mount_values_at_own_frequency(
    table: PropertyTable, mass_share: float, axis: int = 1
) -> tuple[float, float, float]:
    """A tabled mount's stiffness, loss factor and damping at its own frequency on one axis.

    The mount's own frequency is ω = √(k(ω) / m) with m the mass it carries, found by
    :func:`own_frequency` (the iteration the modes use) from the stiffness of the table's
    first row; eq. (34) then takes k, η and b there.

    Parameters
    ----------
    table : PropertyTable
        The mount's table.
    mass_share : float
        Mass the mount carries (static load / g) [kg]; > 0.
    axis : int
        Local axis (1 = the load axis y).

    Returns
    -------
    tuple of float
        k [N/m], η [-] and b [N s/m] at the own frequency.
    """

    def at(w: float) -> tuple[float, float, float]:
        k, eta, b = (float(v[0, axis]) for v in table.at(np.array([w / (2 * np.pi)])))
        return k, eta, b

    def update(w: float) -> float:
        return float(np.sqrt(max(at(w)[0], 0.0) / mass_share))

    start = float(np.sqrt(max(table.stiffness[0, axis], 0.0) / mass_share))
    omega, _ = own_frequency(update, start)
    return at(omega)
