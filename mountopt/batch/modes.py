"""Natural frequencies and mode shapes of a batch of designs (whitened, batched ``eigh``).

With Ĉ = L⁻¹ C L⁻ᵀ the undamped modes are Ĉ v = ω² v, φ = L⁻ᵀ v. Where a design has a
frequency-dependent mount, each mode r is taken at its own frequency as ``analyze`` does
(``dynamics.frequency_dependent.modes_at_own_frequency``): ω ← ω_r(C(ω)), starting from the
mode of the operating-point stiffness, until the relative change is at most 1e-12 (at most
100 steps); all unconverged (design, mode) pairs of a batch step together.
"""

from __future__ import annotations

import numpy as np

from ..dynamics.decoupling import worst_decoupling as dynamics_worst_decoupling
from .candidates import CandidateTables
from .condensed import condensed_layout
from .layout import WhitenedLayout

__all__ = ["natural_modes", "stiffness_at", "worst_decoupling"]

_OWN_FREQUENCY_RTOL = 1e-12  # as modes_at_own_frequency
_OWN_FREQUENCY_STEPS = 100


def stiffness_at(
    tables: CandidateTables,
    choice: np.ndarray,
    k: np.ndarray,
    factor: np.ndarray,
    frequency_hz: np.ndarray,
) -> np.ndarray:
    """Mount stiffness with every frequency-dependent type at given frequencies.

    Parameters
    ----------
    tables : CandidateTables
        The candidates.
    choice : numpy.ndarray
        Per-mount candidate indices, (D, m).
    k : numpy.ndarray
        Operating-point stiffness, (D, m, 6) [N/m, N m/rad].
    factor : numpy.ndarray
        Stiffness scale per design and mount (tolerance), (D, m) [-].
    frequency_hz : numpy.ndarray
        Frequencies per design, (D, R) [Hz].

    Returns
    -------
    numpy.ndarray
        (D, R, m, 6): ``k`` with the tabled mounts' translational values replaced by
        factor · table stiffness at each frequency.
    """
    out = np.repeat(k[:, None], frequency_hz.shape[1], axis=1)
    for (s, t), table in tables.tables.items():
        sel = np.flatnonzero(choice[:, s] == t)
        if sel.size:
            values = table.at(frequency_hz[sel].ravel())[0].reshape(len(sel), -1, 3)
            out[sel, :, s, :3] = factor[sel, s, None, None] * values
    return out


def natural_modes(
    layout: WhitenedLayout,
    tables: CandidateTables,
    choice: np.ndarray,
    k: np.ndarray,
    factor: np.ndarray,
    vectors: bool = False,
    free: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Squared natural angular frequencies (and whitened shapes) of a batch, ascending.

    Parameters
    ----------
    layout, tables : WhitenedLayout, CandidateTables
        The layout and its candidates.
    choice : numpy.ndarray
        Per-mount candidate indices, (D, m).
    k : numpy.ndarray
        Operating-point stiffness, (D, m, 6).
    factor : numpy.ndarray
        Stiffness scale per design and mount, (D, m).
    vectors : bool
        Also return the whitened mode shapes v (φ = L⁻ᵀ v).
    free : numpy.ndarray, optional
        Number of free motions of each design, (D,): with stiff joints the suspension modes
        above them are refined by the exact condensed iteration, as ``analyze`` refines them
        (:mod:`mountopt.batch.condensed`; frequencies only, not for tabled designs).

    Returns
    -------
    tuple
        ω² (D, n) [rad²/s²] and v (D, n, n) (columns, same order) or None.
    """
    c_hat = layout.stiffness(k)
    if vectors:
        omega2, shapes = np.linalg.eigh(c_hat)
    else:
        omega2, shapes = np.linalg.eigvalsh(c_hat), None
    has_table = tables.has_table(choice).any(axis=1)
    condensed = condensed_layout(layout) if free is not None else None
    if condensed is not None:
        plain = np.flatnonzero(~has_table)
        omega2[plain] = condensed.refine(k[plain], omega2[plain], free[plain])
    tabled = np.flatnonzero(has_table)
    if tabled.size:
        w2, v = _own_frequency(
            layout, tables, choice[tabled], k[tabled], factor[tabled], omega2[tabled], vectors
        )
        omega2[tabled] = w2
        if vectors:
            shapes[tabled] = v
    return omega2, shapes


def _own_frequency(layout, tables, choice, k, factor, omega2, vectors):
    """Each mode at its own frequency (fixed-point iteration per design and mode)."""
    d, n = omega2.shape
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    shapes = np.zeros((d, n, n)) if vectors else None
    active = np.ones((d, n), dtype=bool)
    for _ in range(_OWN_FREQUENCY_STEPS):
        rows, modes = np.nonzero(active)
        if rows.size == 0:
            break
        freq = (omega[rows, modes] / (2 * np.pi))[:, None]
        k_at = stiffness_at(tables, choice[rows], k[rows], factor[rows], freq)[:, 0]
        c_hat = layout.stiffness(k_at)
        if vectors:
            values, v = np.linalg.eigh(c_hat)
            shapes[rows, :, modes] = v[np.arange(len(rows)), :, modes]
        else:
            values = np.linalg.eigvalsh(c_hat)
        new = np.sqrt(np.clip(values[np.arange(len(rows)), modes], 0.0, None))
        converged = np.abs(new - omega[rows, modes]) <= _OWN_FREQUENCY_RTOL * np.maximum(
            new, 1e-300
        )
        omega[rows, modes] = new
        active[rows[converged], modes[converged]] = False
    order = np.argsort(omega, axis=1, kind="stable")
    omega = np.take_along_axis(omega, order, axis=1)
    if vectors:
        shapes = np.take_along_axis(shapes, order[:, None, :], axis=2)
    return omega**2, shapes


def worst_decoupling(layout: WhitenedLayout, vectors: np.ndarray) -> np.ndarray:
    """Smallest dominant machine-level kinetic-energy share over the suspension modes [-].

    With Ĉv = ω²v the mode is φ = L⁻ᵀv; the shares are those of
    :func:`mountopt.dynamics.decoupling.worst_decoupling` (one implementation).
    """
    return dynamics_worst_decoupling(layout.model, layout.mass, layout.whiten.T @ vectors)
