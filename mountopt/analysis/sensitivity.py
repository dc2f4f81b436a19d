"""Exact modal sensitivities of the natural frequencies to the mounts' stiffness.

For a simple undamped mode with mass-normalised shape φ_r (φ_rᵀ M φ_r = 1), ω_r² = φ_rᵀ K φ_r
and K = Σ_s G_sᵀ diag(k_s) G_s (eq. 10–11), so the derivative of ω_r² with respect to the
stiffness k_sj of element s on its local axis j is (Nelson; the Rayleigh quotient is
stationary at an eigenvector)

    ∂ω_r²/∂k_sj = φ_rᵀ (∂K/∂k_sj) φ_r = (G_s φ_r)_j²,

and ∂f_r/∂k_sj = ∂ω_r²/∂k_sj / (8 π² f_r). Scaling every stiffness of mount s by a factor c_s
(what a softer or stiffer catalogue type of the same make does) gives

    ∂f_r/∂ln c_s = Σ_j k_sj (G_s φ_r)_j² / (8 π² f_r) = f_r · E_rs / (2 E_r),

with E_rs the strain energy of mount s in mode r and E_r = ω_r² the total: the share of the
mode's strain energy a mount carries is twice its relative sensitivity. Exact for distinct
frequencies; for a repeated frequency the derivative of the pair is not defined and these
are the values for the shapes returned.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..dynamics import Model

__all__ = ["frequency_sensitivity", "mount_scale_sensitivity", "strain_energy_shares"]


def _modal_strains(model: Model, shapes: np.ndarray) -> np.ndarray:
    """(G_s φ_r), shape (n_modes, n_elements, 6)."""
    return np.einsum("sjn,nr->rsj", model.element_jacobians, np.asarray(shapes, dtype=float))


def frequency_sensitivity(model: Model, shapes: np.ndarray, frequency_hz: np.ndarray) -> np.ndarray:
    """∂f_r/∂k_sj for every mode, element and local axis [Hz per N/m, Hz per N m/rad].

    Parameters
    ----------
    model : Model
        The model (linearised about its static operating point).
    shapes : numpy.ndarray
        Mass-normalised mode shapes on the kept coordinates, columns, (n, n_modes).
    frequency_hz : numpy.ndarray
        Their natural frequencies [Hz], (n_modes,); a zero frequency gives nan.

    Returns
    -------
    numpy.ndarray
        Shape (n_modes, n_elements, 6): axes 0–2 translational, 3–5 rotational.
    """
    d_omega2 = _modal_strains(model, shapes) ** 2
    f = np.asarray(frequency_hz, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(f > 0, 1.0 / (8 * np.pi**2 * f), np.nan)
    return d_omega2 * scale[:, None, None]


def strain_energy_shares(model: Model, shapes: np.ndarray) -> np.ndarray:
    """Share of each mode's strain energy held by each element, (n_modes, n_elements) [-]."""
    strains = _modal_strains(model, shapes)
    stiffness = np.array([e.stiffness6 for e in model.elements])
    energy = (stiffness[None] * strains**2).sum(axis=2)
    total = energy.sum(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(total > 0, energy / total, np.nan)


def mount_scale_sensitivity(
    model: Model, shapes: np.ndarray, frequency_hz: np.ndarray
) -> np.ndarray:
    """∂f_r/∂ln c_s: the change of each frequency per relative change of each mount [Hz].

    c_s multiplies every stiffness of mount s (translational and rotational). Multiply by
    0.1 for the change of a 10 % stiffer mount.

    Returns
    -------
    numpy.ndarray
        Shape (n_modes, n_mounts), mounts in ``model.mounts`` order.
    """
    sens = frequency_sensitivity(model, shapes, frequency_hz)
    stiffness = np.array([e.stiffness6 for e in model.elements])
    is_mount = np.array([e.is_mount for e in model.elements])
    return (sens * stiffness[None]).sum(axis=2)[:, is_mount]
