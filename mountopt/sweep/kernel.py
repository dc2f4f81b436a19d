"""Batched responses and re-screens of many designs, built on a :class:`LayoutEvaluator`.

The evaluator (``mountopt.optimize.evaluate``) screens a chunk of designs: natural
frequencies, the static operating point and the constraint flags. This module adds what a
sweep needs beyond it:

- the floor-force ratio and the design-point displacement over the running speeds
  (DESIGN §5) for a whole chunk, by the exact modal sum of the damped (state-space) modes —
  one batched eigen-decomposition of the 2n×2n state matrix per design instead of 101 complex
  n×n solves — or by the batched direct solve;
- a screen with explicit per-mount stiffness scale factors (manufacturing tolerance of the
  rubber), for the robustness study.

Everything is whitened by the mass matrix once (M = L Lᵀ, y = Lᵀ δ): the stiffness of a chunk
is c₀ + Σ_sa k_sa ĝ_saᵀ ĝ_sa by one matrix product, the damped modes come from the state
matrix [[−B̂, −K̂], [I, 0]] of ÿ + B̂ẏ + K̂y = L⁻¹F.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..dynamics.nonlinear import ForceDeflectionCurve
from ..optimize.evaluate import SPEED_POINTS, LayoutEvaluator

__all__ = ["BatchKernel"]

# Work arrays of one sub-batch are kept near this size [bytes]: small enough to stay in cache
# and to avoid fresh page faults (measured: 4 MB runs 1.4× faster than 48 MB).
_WORK_BYTES = 4 * 2**20
# Relative disagreement between the modal sum and a direct solve at the worst speed above
# which a design is recomputed by the direct solve (near-defective eigenvector bases).
_CHECK_RTOL = 1e-7


def _contract(values: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """Σ_sa values[d, s, a] basis[s, a] for a chunk, (D, n, n)."""
    m, six, n, _ = basis.shape
    return (values.reshape(len(values), m * six) @ basis.reshape(m * six, n * n)).reshape(
        len(values), n, n
    )


class BatchKernel:
    """Responses and scaled re-screens of chunks of designs of one layout.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The design space and mount positions; its model, mass matrix, study and
        ``operating_stiffness`` are used, its screen is the nominal screen.
    """

    def __init__(self, evaluator: LayoutEvaluator) -> None:
        self.evaluator = evaluator
        space = evaluator.space
        study = evaluator.study
        model = evaluator.model
        self.space = space
        n = model.n_dofs
        self.n = n
        mounts = list(evaluator.mount_elements)
        jac = model.element_jacobians
        factor = np.linalg.cholesky(evaluator.mass)
        whiten = scipy.linalg.solve_triangular(factor, np.eye(n), lower=True)  # L⁻¹
        self._whiten = whiten
        g_hat = jac[mounts] @ whiten.T  # (m, 6, n): G_s L⁻ᵀ
        self._basis_hat = np.einsum("sai,saj->saij", g_hat, g_hat)
        fixed = [s for s in range(len(model.elements)) if s not in mounts]
        c0 = np.zeros((n, n))
        b0 = np.zeros((n, n))
        h0 = np.zeros((n, n))
        for s in fixed:
            e = model.elements[s]
            gs = jac[s]
            c0 += gs.T @ (e.stiffness6[:, None] * gs)
            b0 += gs.T @ (e.damping6[:, None] * gs)
            h0 += gs.T @ ((e.loss_factor6 * e.stiffness6)[:, None] * gs)
        self._c0_hat = whiten @ c0 @ whiten.T
        self._b0_hat = whiten @ b0 @ whiten.T
        self._h0_hat = whiten @ h0 @ whiten.T
        axes = np.array([model.elements[s].axes for s in mounts])  # (m, 3, 3)
        # Floor force per unit local value, whitened: R_s[a, b] ĝ_s[a, i] → (m, 3, 3, n).
        self._force_basis_hat = np.einsum("sab,sai->sabi", axes, g_hat[:, :3])
        self._tables()
        self._loads = np.array(
            [model.point_load(e.body, e.point, e.force) for e in study.excitations]
        ).reshape(-1, n)
        self._amplitudes = np.array([e.amplitude for e in study.excitations])
        self._loads_hat = self._loads @ whiten.T  # (E, n): L⁻¹ F
        design = space.problem.design
        self._point_hat = None
        if design.point is not None:
            body = [b.name for b in model.bodies].index(design.point_body)
            self._point_hat = model.point_jacobian(body, np.asarray(design.point, float)) @ (
                whiten.T
            )
        speed = study.speed_range_hz
        self._omega = (
            None if speed is None else 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
        )

    # -- tables ------------------------------------------------------------------------------
    def _tables(self) -> None:
        """Per mount and candidate: stiffness, damping, loss factor, curve, rating, price."""
        mounts = self.space.mounts
        m = len(mounts)
        width = max(len(c.candidates) for c in mounts)
        self.k_table = np.zeros((m, width, 6))
        self.b_table = np.zeros((m, width, 6))
        self.eta_table = np.zeros((m, width, 6))
        self.ratio_table = np.ones((m, width))
        self.range_table = np.tile([-np.inf, np.inf], (m, width, 1))
        self.price_table = np.full((m, width), np.nan)
        self.curves: dict[tuple[int, int], ForceDeflectionCurve] = {}
        for s, choice in enumerate(mounts):
            for t, kind in enumerate(choice.candidates):
                self.k_table[s, t, :3] = kind.stiffness
                self.k_table[s, t, 3:] = kind.rotational_stiffness
                self.b_table[s, t, :3] = kind.damping
                self.b_table[s, t, 3:] = kind.rotational_damping
                self.eta_table[s, t] = kind.loss_factor6
                if kind.load_range is not None:
                    self.range_table[s, t] = kind.load_range
                if kind.price is not None:
                    self.price_table[s, t] = kind.price
                if kind.force_deflection is not None:
                    pts = np.asarray(kind.force_deflection, dtype=float)
                    self.curves[(s, t)] = ForceDeflectionCurve(pts[:, 0], pts[:, 1])
                    self.ratio_table[s, t] = float(kind.dynamic_ratio or 1.0)
        self.hysteretic = bool(np.any(self.eta_table)) or bool(np.any(self._h0_hat))

    def per_mount(self, table: np.ndarray, choice: np.ndarray) -> np.ndarray:
        """Look a (m, T, ...) table up for per-mount choices (D, m) → (D, m, ...)."""
        return table[np.arange(choice.shape[1]), choice]

    # -- nominal operating point -------------------------------------------------------------
    def dynamic_stiffness(
        self, choice: np.ndarray, compression: np.ndarray, scale: np.ndarray | None = None
    ) -> np.ndarray:
        """Dynamic stiffness at a known static compression (the evaluator's rule).

        Parameters
        ----------
        choice : numpy.ndarray
            Per-mount candidate indices, (D, m).
        compression : numpy.ndarray
            Static compression of each mount, (D, m) [m], e.g. ``Evaluation.compression``.
        scale : numpy.ndarray, optional
            Stiffness factor per design and mount (as in ``LayoutEvaluator.screen``), (D, m).

        Returns
        -------
        numpy.ndarray
            k (D, m, 6) [N/m, N m/rad]: the catalogue values times the factor; for a type
            with a force–deflection curve, every translational axis scaled by
            factor · F'(d_st) · dynamic_ratio / k_y.
        """
        factor_all = np.ones(choice.shape) if scale is None else np.asarray(scale, float)
        k = self.per_mount(self.k_table, choice) * factor_all[..., None]
        for (s, t), curve in self.curves.items():
            sel = choice[:, s] == t
            if sel.any():
                factor = (
                    factor_all[sel, s]
                    * curve.tangent(compression[sel, s])
                    * self.ratio_table[s, t]
                    / self.k_table[s, t, 1]
                )
                k[sel, s, :3] = self.k_table[s, t, :3] * factor[:, None]
        return k

    # -- responses ---------------------------------------------------------------------------
    def method_for(self, method: str = "auto") -> str:
        """The response method used for ``method``.

        ``auto`` is the modal sum where the state matrix is real (1.5× the direct solve at 6
        and 18 coordinates, even at 30: benchmarks/README.md); with loss factors the state
        matrix is complex, its eigen-decomposition costs about 3× the real one and the
        direct solve is faster.
        """
        if method in ("modal", "direct"):
            return method
        if method != "auto":
            raise ValueError(f"unknown response method {method!r}; use auto, modal or direct")
        if self.hysteretic:
            return "direct"
        return "modal"

    def responses(
        self,
        choice: np.ndarray,
        k_dynamic: np.ndarray,
        method: str = "auto",
    ) -> tuple[np.ndarray, np.ndarray]:
        """Floor-force ratio T and design-point displacement over the running speeds.

        T = max over excitations and the 101 speeds of ``numpy.linspace(speed_range)`` of
        |Σ_s f_s| / amplitude, f_s = R_sᵀ (k_s(1 + iη_s) + iΩ b_s) e_s the force of mount s on
        the floor (DESIGN §5); the displacement is the max of |u(point)| likewise (nan without
        ``design.point``). Both are nan without a speed range or excitations.

        Parameters
        ----------
        choice : numpy.ndarray
            Per-mount candidate indices, (D, m) (damping and loss factors come from them).
        k_dynamic : numpy.ndarray
            Dynamic stiffness of each mount, (D, m, 6) [N/m, N m/rad].
        method : {"auto", "modal", "direct"}
            Modal sum of the damped modes (checked against a direct solve at the worst speed
            of each design, recomputed directly where they differ) or batched direct solve.

        Returns
        -------
        tuple of numpy.ndarray
            T [-] and displacement [m], each (D,).
        """
        d_total = len(choice)
        force = np.full(d_total, np.nan)
        disp = np.full(d_total, np.nan)
        if self._omega is None or len(self._amplitudes) == 0 or d_total == 0:
            return force, disp
        chosen = self.method_for(method)
        n, n_exc, n_freq = self.n, len(self._amplitudes), len(self._omega)
        per_design = n_freq * n_exc * max(2 * n * 6, n * n * 2) * 16
        batch = max(1, _WORK_BYTES // per_design)
        b = self.per_mount(self.b_table, choice)
        eta = self.per_mount(self.eta_table, choice)
        for start in range(0, d_total, batch):
            sl = slice(start, start + batch)
            k_hat, h_hat, b_hat, pk, pb = self._operators(k_dynamic[sl], b[sl], eta[sl])
            if chosen == "modal":
                f, u = self._modal(k_hat, h_hat, b_hat, pk, pb)
                bad = self._check(k_hat, h_hat, b_hat, pk, pb, f)
                if bad.any():
                    fd, ud = self._direct(
                        k_hat[bad],
                        None if h_hat is None else h_hat[bad],
                        b_hat[bad],
                        pk[bad],
                        pb[bad],
                    )
                    f[bad], u[bad] = fd, ud
            else:
                f, u = self._direct(k_hat, h_hat, b_hat, pk, pb)
            force[sl] = f.max(axis=(1, 2))
            if self._point_hat is not None:
                disp[sl] = u.max(axis=(1, 2))
        return force, disp

    def _operators(self, k, b, eta):
        """Whitened K̂, Ĥ (or None), B̂ and the floor-force operators P_k, P_b (D, 3, n)."""
        k_hat = self._c0_hat + _contract(k, self._basis_hat)
        b_hat = self._b0_hat + _contract(b, self._basis_hat)
        h_hat = None
        k_complex = k[..., :3].astype(complex)
        if self.hysteretic:
            h_hat = self._h0_hat + _contract(eta * k, self._basis_hat)  # all six axes
            k_complex = k[..., :3] * (1 + 1j * eta[..., :3])
        pk = np.einsum("dsa,sabi->dbi", k_complex, self._force_basis_hat)
        pb = np.einsum("dsa,sabi->dbi", b[..., :3], self._force_basis_hat)
        return k_hat, h_hat, b_hat, pk, pb

    def _modal(self, k_hat, h_hat, b_hat, pk, pb):
        """|f| / amplitude and |u(point)| on the speed grid by the damped modal sum.

        Returns arrays (d, F, E): per design, speed and excitation.
        """
        n = self.n
        d = len(k_hat)
        n_exc = len(self._amplitudes)
        kc = k_hat if h_hat is None else k_hat + 1j * h_hat
        state = np.zeros((d, 2 * n, 2 * n), dtype=kc.dtype)
        state[:, :n, :n] = -b_hat
        state[:, :n, n:] = -kc
        state[:, n:, :n] = np.eye(n)
        lam, vec = np.linalg.eig(state)  # state z = (ẏ, y): ż = S z + (L⁻¹F, 0)
        rhs = np.zeros((2 * n, n_exc))
        rhs[:n] = self._loads_hat.T
        gains = np.linalg.solve(vec, np.broadcast_to(rhs, (d, *rhs.shape)))  # (d, 2n, E)
        lower = vec[:, n:, :]  # y = Σ_r lower[:, r] q_r,  q_r = gain_r / (iΩ − λ_r)
        omega = self._omega
        # 1 / (iΩ − λ) in real arithmetic, and the same times iΩ (for the damping forces).
        re = -lam.real[:, None, :]
        im = omega[None, :, None] - lam.imag[:, None, :]
        den = re * re + im * im
        inv = np.empty((d, len(omega), 4 * n), dtype=complex)
        inv.real[..., : 2 * n] = re / den
        inv.imag[..., : 2 * n] = -im / den
        inv[..., 2 * n :] = inv[..., : 2 * n] * (1j * omega)[None, :, None]
        ops = [pk @ lower, pb @ lower]  # (d, 3, 2n) each
        blocks = [np.einsum("dcr,dre->drec", op, gains).reshape(d, 2 * n, 3 * n_exc) for op in ops]
        total = (inv @ np.concatenate(blocks, axis=1)).reshape(d, len(omega), n_exc, 3)
        force = (
            np.sqrt(
                np.einsum("dfec,dfec->dfe", total.real, total.real)
                + np.einsum("dfec,dfec->dfe", total.imag, total.imag)
            )
            / self._amplitudes
        )
        disp = None
        if self._point_hat is not None:
            wp = self._point_hat @ lower  # (d, 3, 2n)
            block = np.einsum("dcr,dre->drec", wp, gains).reshape(d, 2 * n, 3 * n_exc)
            u = (inv[..., : 2 * n] @ block).reshape(d, len(omega), n_exc, 3)
            disp = np.sqrt(
                np.einsum("dfec,dfec->dfe", u.real, u.real)
                + np.einsum("dfec,dfec->dfe", u.imag, u.imag)
            )
        return force, disp

    def _direct(self, k_hat, h_hat, b_hat, pk, pb, omega=None):
        """|f| / amplitude and |u(point)| by batched direct solves (Z(Ω) y = L⁻¹F)."""
        omega = self._omega if omega is None else omega
        n = self.n
        kc = k_hat if h_hat is None else k_hat + 1j * h_hat
        z = (
            kc[:, None]
            - (omega**2)[None, :, None, None] * np.eye(n)
            + 1j * omega[None, :, None, None] * b_hat[:, None]
        )  # (d, F, n, n)
        y = np.linalg.solve(
            z, np.broadcast_to(self._loads_hat.T, (*z.shape[:2], n, len(self._amplitudes)))
        )  # (d, F, n, E)
        y = y.transpose(0, 1, 3, 2)  # (d, F, E, n)
        total = y @ pk.transpose(0, 2, 1)[:, None] + (1j * omega)[None, :, None, None] * (
            y @ pb.transpose(0, 2, 1)[:, None]
        )
        force = np.linalg.norm(total, axis=-1) / self._amplitudes
        disp = None
        if self._point_hat is not None:
            disp = np.linalg.norm(y @ self._point_hat.T, axis=-1)
        return force, disp

    def _check(self, k_hat, h_hat, b_hat, pk, pb, force) -> np.ndarray:
        """Designs whose modal force at its worst speed disagrees with a direct solve."""
        d = len(k_hat)
        flat = force.reshape(d, -1)
        worst = np.argmax(flat, axis=1)
        freq, exc = np.unravel_index(worst, force.shape[1:])
        omega = self._omega[freq]
        kc = k_hat if h_hat is None else k_hat + 1j * h_hat
        z = kc - (omega**2)[:, None, None] * np.eye(self.n) + 1j * omega[:, None, None] * b_hat
        y = np.linalg.solve(z, self._loads_hat[exc][..., None])[..., 0]  # (d, n)
        total = np.einsum("dbi,di->db", pk, y) + 1j * omega[:, None] * np.einsum(
            "dbi,di->db", pb, y
        )
        direct = np.linalg.norm(total, axis=1) / self._amplitudes[exc]
        modal = flat[np.arange(d), worst]
        return ~(np.abs(modal - direct) <= _CHECK_RTOL * np.abs(direct)) | ~np.isfinite(modal)
