"""The model of a design space at fixed mount positions, whitened by its mass matrix.

Stiffness is linear in each mount's per-axis values: C(k) = C₀ + Σ_sa k_sa G_saᵀ G_sa, with
G_sa row a of mount s's Jacobian (eq. 9 written with Jacobians) and C₀ the joints. With
M = L Lᵀ (Cholesky, once) and y = Lᵀ δ every matrix is whitened, Ĉ = L⁻¹ C L⁻ᵀ, so the
stiffness of a whole chunk of designs is one matrix product of the per-mount values with the
whitened bases ĝ_saᵀ ĝ_sa (ĝ_sa = G_sa L⁻ᵀ), and its natural frequencies are the ordinary
eigenvalues of Ĉ (Ĉ v = ω² v, mode shape φ = L⁻ᵀ v).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..analysis.build import Study
from ..dynamics import assemble, tilt_rows

__all__ = ["WhitenedLayout", "contract"]


def contract(values: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Σ_sa values[..., s, a] basis[s, a] for a stack of designs.

    Parameters
    ----------
    values : numpy.ndarray
        Per-design (and optionally per-frequency) values, (..., m, a).
    basis : numpy.ndarray
        Per mount and local axis, (m, a, n, n).

    Returns
    -------
    numpy.ndarray
        (..., n, n), of the common dtype.
    """
    m, _, n, _ = basis.shape
    axes = values.shape[-1]
    lead = values.shape[:-2]
    flat = values.reshape(-1, m * axes) @ basis[:, :axes].reshape(m * axes, n * n)
    return flat.reshape(*lead, n, n)


class WhitenedLayout:
    """Whitened per-mount bases, constant parts and load vectors of one layout.

    Parameters
    ----------
    study : Study
        The design's study (``build_study``) at the positions wanted; only its geometry, the
        joints, the excitations and the design point are used, not the mounts' values.
    point : tuple, optional
        (body index, point [m]) of the design point whose displacement is reported.

    Attributes
    ----------
    model : Model
        The kernel model of the study.
    n : int
        Kept coordinates.
    mount_elements : list of int
        Element index of each mount, in the order of the problem's mounts.
    mass : numpy.ndarray
        M, (n, n) [kg, kg m²].
    whiten : numpy.ndarray
        L⁻¹ with M = L Lᵀ, (n, n).
    jacobians : numpy.ndarray
        G_s of the mounts, (m, 6, n).
    basis, basis_hat : numpy.ndarray
        G_saᵀ G_sa and ĝ_saᵀ ĝ_sa, (m, 6, n, n).
    c0, b0, h0 : numpy.ndarray
        Stiffness, damping and hysteretic matrices of everything that is not a mount (the
        joints), (n, n); ``c0_hat`` … ``h0_hat`` whitened.
    axes : numpy.ndarray
        Rows of each mount's local axes in global coordinates, (m, 3, 3).
    force_basis_hat : numpy.ndarray
        R_s[a, b] ĝ_s[a, i]: the floor force Σ_s R_sᵀ diag(z_s) G_s δ of whitened motion y is
        Σ_sa z_sa force_basis_hat[s, a] y, (m, 3, 3, n).
    gravity : numpy.ndarray
        Gravity load on the coordinates, (n,) [N, N m].
    loads_hat, amplitudes : numpy.ndarray
        L⁻¹ F of each harmonic excitation, (E, n), and its amplitude, (E,) [N].
    point_hat : numpy.ndarray or None
        Jacobian of the design point, whitened, (3, n).
    tilt_rows : list of list of int
        Per body standing on mounts: its rotation coordinates about horizontal axes.
    """

    def __init__(self, study: Study, point: tuple[int, np.ndarray] | None = None) -> None:
        model = study.model
        self.study = study
        self.model = model
        n = model.n_dofs
        self.n = n
        mounts = [s for s, e in enumerate(model.elements) if e.is_mount]
        self.mount_elements = mounts
        jac = model.element_jacobians  # (E, 6, n)
        fixed = type(model)(
            model.bodies,
            tuple(e for s, e in enumerate(model.elements) if s not in mounts),
            model.dofs,
            model.vertical,
            model.gravity,
        )
        base = assemble(fixed)
        self.mass = base.mass
        self.whiten = scipy.linalg.solve_triangular(
            np.linalg.cholesky(self.mass), np.eye(n), lower=True
        )
        w = self.whiten
        g = jac[mounts]
        self.jacobians = g
        self.basis = np.einsum("sai,saj->saij", g, g)
        g_hat = g @ w.T
        self.basis_hat = np.einsum("sai,saj->saij", g_hat, g_hat)
        self.c0, self.b0, self.h0 = base.stiffness, base.damping, base.hysteretic
        self.c0_hat, self.b0_hat, self.h0_hat = (w @ a @ w.T for a in (self.c0, self.b0, self.h0))
        self.axes = np.array([model.elements[s].axes for s in mounts]).reshape(-1, 3, 3)
        self.force_basis_hat = np.einsum("sab,sai->sabi", self.axes, g_hat[:, :3])
        self.gravity = model.gravity_load()
        loads = np.array(
            [model.point_load(e.body, e.point, e.force) for e in study.excitations]
        ).reshape(-1, n)
        self.loads_hat = loads @ w.T
        self.amplitudes = np.array([e.amplitude for e in study.excitations])
        self.point_hat = None
        if point is not None:
            self.point_hat = model.point_jacobian(point[0], np.asarray(point[1], float)) @ w.T
        self.tilt_rows = tilt_rows(model, mounts)

    def unit_loads(self, excitations) -> np.ndarray:
        """Whitened unit loads L⁻¹q of harmonic excitations, complex, (E, n).

        Parameters
        ----------
        excitations : sequence of HarmonicExcitation
            Forces, unbalances (q complex: two components in quadrature) or torques.
        """
        loads = [h.unit_load(self.model) for h in excitations]
        return np.array(loads, dtype=complex).reshape(-1, self.n) @ self.whiten.T

    def stiffness(self, k: np.ndarray, whitened: bool = True) -> np.ndarray:
        """C (or Ĉ) of a stack of designs from per-mount local values k (..., m, 6)."""
        if whitened:
            return self.c0_hat + contract(k, self.basis_hat)
        return self.c0 + contract(k, self.basis)
