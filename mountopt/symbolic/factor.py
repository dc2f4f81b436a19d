"""The slack formulation of "every suspension mode ≤ ω_max": A(p) = L Lᵀ, once.

OPTIMISATION-NOTES: with the whitened slack matrix A(p) of
:meth:`~mountopt.symbolic.model.SymbolicMounts.frequency_slack` (A ⪰ 0 exactly when the
modes meet the limit), the constraint is written as A(p) = L Lᵀ on the lower triangle, with an
auxiliary lower-triangular L whose diagonal is non-negative. Unlike a λ_max formulation it
stays smooth and reliable at repeated eigenvalues. Every program that limits the modes (the
positions and angles program in ``running.py``, the roll-decoupling program in ``focal.py``)
builds it here.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["SlackFactor", "psd_factor", "slack_factor"]


@dataclass(frozen=True)
class SlackFactor:
    """The rows A − L Lᵀ = 0 of one slack matrix and the variables L.

    Attributes
    ----------
    variables : casadi.SX or casadi.MX
        The entries of L on the lower triangle, in the order of ``tril``.
    rows : casadi.SX or casadi.MX
        (A − L Lᵀ) on the lower triangle, in the same order; each must equal 0.
    tril : (numpy.ndarray, numpy.ndarray)
        Row and column indices of the lower triangle (:func:`numpy.tril_indices`).
    """

    variables: ca.SX | ca.MX
    rows: ca.SX | ca.MX
    tril: tuple[np.ndarray, np.ndarray]

    @property
    def lower_bounds(self) -> np.ndarray:
        """Bounds of the variables from below: 0 on L's diagonal, −inf off it."""
        rows, cols = self.tril
        return np.where(rows == cols, 0.0, -np.inf)

    @property
    def upper_bounds(self) -> np.ndarray:
        """Bounds of the variables from above: +inf."""
        return np.full(len(self.tril[0]), np.inf)

    def start(self, slack: np.ndarray) -> np.ndarray:
        """The variables' starting values at a point with slack matrix ``slack`` (numeric)."""
        return psd_factor(slack)[self.tril]


def slack_factor(slack: ca.SX | ca.MX) -> SlackFactor:
    """A(p) = L Lᵀ on the lower triangle, with new symbols L of the slack's own kind.

    Parameters
    ----------
    slack : casadi.SX or casadi.MX
        The symbolic slack matrix A, (n_a, n_a).

    Returns
    -------
    SlackFactor
        Its rows (n_a (n_a + 1) / 2 of them, each = 0) and variables.
    """
    kind = ca.SX if isinstance(slack, ca.SX) else ca.MX
    n_a = slack.shape[0]
    rows, cols = np.tril_indices(n_a)
    n_l = len(rows)
    variables = kind.sym("L", n_l)
    flat = [int(i + j * n_a) for i, j in zip(rows, cols, strict=True)]
    placement = ca.DM(ca.Sparsity.triplet(n_a * n_a, n_l, flat, list(range(n_l))), 1.0)
    lower = ca.reshape(ca.mtimes(placement, variables), n_a, n_a)
    residual = ca.vec(slack)[flat] - ca.vec(ca.mtimes(lower, lower.T))[flat]
    return SlackFactor(variables, residual, (rows, cols))


def psd_factor(slack: np.ndarray, floor: float = 1e-6) -> np.ndarray:
    """Lower Cholesky factor of a symmetric matrix projected onto {A ⪰ floor·I}.

    The starting L of the slack formulation A(p) = L Lᵀ (OPTIMISATION-NOTES) at a point where
    A may be indefinite: A's eigenvalues below ``floor`` are raised to it.
    """
    values, vectors = np.linalg.eigh(0.5 * (slack + slack.T))
    return np.linalg.cholesky((vectors * np.maximum(values, floor)) @ vectors.T)
