"""Floor forces and design-point motion of a batch of designs over a frequency grid.

Everything is whitened (y = Lᵀδ, M = LLᵀ): ÿ + B̂ẏ + (K̂ + iĤ)y = L⁻¹F. Three exact methods:

- **modal sum** of the damped modes of the state matrix S = [[−B̂, −K̂], [I, 0]] (eq. 28): one
  eigen-decomposition per design instead of one solve per frequency. Where S is real (no loss
  factor) its poles come in conjugate pairs (or pairs of real poles), and each pair's two
  terms R/(iΩ − λ) + R'/(iΩ − λ') combine into the real second-order term
  (iΩ(R + R') − (Rλ' + R'λ)) / (λλ' − Ω² − iΩ(λ + λ')), so the sum over the 101 speeds is two
  real matrix products per design. With loss factors S is complex and every pole is summed.
  Each design's modal value at its worst speed is checked against a direct solve; where they
  differ by more than 1e-7 (relative; a nearly defective eigenvector basis) the design is
  recomputed by the direct solve.
- **direct** solve of Z(Ω) y = L⁻¹F, batched over designs and frequencies (LAPACK).
- **compiled** direct solve (numba, :mod:`mountopt.batch.compiled`): L D Lᵀ per design and
  speed, every solution verified by its backward error, failures re-solved by LAPACK.
- **frequency tables**: a direct solve with every tabled mount's stiffness, loss factor and
  damping at each Ω (the modal sum assumes constant matrices), as ``analyze`` does.

The floor force is f = Σ_s R_sᵀ (k_s(1 + iη_s) + iΩ b_s) e_s with e_s = G_s δ the mount's
deformation (the floor does not move under a machine force, DESIGN §5).
"""

from __future__ import annotations

import numpy as np

from ..dynamics import mount_phase_lags
from . import compiled
from .candidates import CandidateTables
from .layout import WhitenedLayout, contract

__all__ = ["ResponseKernel"]

# Work arrays of one sub-batch are kept near this size [bytes]: small enough to stay in cache
# and to avoid fresh page faults (measured: 4 MB runs 1.4× faster than 48 MB).
WORK_BYTES = 4 * 2**20
# Relative disagreement between the modal sum and a direct solve at the worst speed above
# which a design is recomputed by the direct solve (near-defective eigenvector bases).
CHECK_RTOL = 1e-7


def _abs(re: np.ndarray, im: np.ndarray) -> np.ndarray:
    """|re + i·im| summed over the last axis in squares: the Euclidean norm of a 3-vector."""
    return np.sqrt(np.einsum("...c,...c->...", re, re) + np.einsum("...c,...c->...", im, im))


def _pairs(lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pole pairs of real state matrices: conjugate pairs and pairs of real poles.

    LAPACK returns a conjugate pair at consecutive positions, Im > 0 first; the real poles
    (an even number) are paired in the order they come.

    Returns
    -------
    tuple of numpy.ndarray
        first, second (D, n) positions, and ok (D,): the pairing is exact (a design that fails
        it is left to the direct solve).
    """
    d, two_n = lam.shape
    n = two_n // 2
    pos = np.broadcast_to(np.arange(two_n), lam.shape)
    leader = lam.imag > 0
    real = lam.imag == 0
    rank = np.cumsum(real, axis=1) - 1
    first_real = real & (rank % 2 == 0)
    first = np.argsort(np.where(leader | first_real, pos, two_n + pos), axis=1)[:, :n]
    real_pos = np.argsort(np.where(real, pos, two_n + pos), axis=1)
    rows = np.arange(d)[:, None]
    is_leader = leader[rows, first]
    next_real = real_pos[rows, np.clip(rank[rows, first] + 1, 0, two_n - 1)]
    second = np.where(is_leader, np.clip(first + 1, 0, two_n - 1), next_real)
    count_ok = (leader | first_real).sum(axis=1) == n
    l1, l2 = lam[rows, first], lam[rows, second]
    partner_ok = np.where(is_leader, l2 == np.conj(l1), real[rows, second] & (second != first))
    return first, second, count_ok & partner_ok.all(axis=1)


def _compiled_form(k_hat, h_hat, b_hat, pk, pb) -> tuple[np.ndarray, ...]:
    """The operators of :meth:`ResponseKernel.operators` as the compiled solves take them:
    Ĥ as zeros where there are no loss factors (None)."""
    return k_hat, (np.zeros_like(k_hat) if h_hat is None else h_hat), b_hat, pk, pb


class ResponseKernel:
    """Responses of batches of designs of one layout.

    Parameters
    ----------
    layout : WhitenedLayout
        The layout (whitened bases, excitations, design point).
    tables : CandidateTables
        The candidates (for the frequency-table method).
    """

    def __init__(self, layout: WhitenedLayout, tables: CandidateTables) -> None:
        self.layout = layout
        self.tables = tables
        self.n = layout.n
        self.hysteretic = tables.hysteretic or bool(np.any(layout.h0_hat))
        self._table_values: dict[tuple[int, int, bytes], tuple[np.ndarray, ...]] = {}

    def method_for(self, method: str = "auto") -> str:
        """The response method used for ``method`` on designs without frequency tables.

        ``auto`` is the compiled verified direct solve (:mod:`mountopt.batch.compiled`) where
        numba is installed — the fastest at 6 to 30 coordinates (benchmarks/README.md);
        without numba, the modal sum where the state matrix is real and the batched direct
        solve with loss factors (a complex state matrix's eigen-decomposition costs about 3×
        the real one).
        """
        if method in ("modal", "direct", "compiled"):
            if method == "compiled" and not compiled.available:
                raise ValueError("the compiled response method needs numba")
            return method
        if method != "auto":
            raise ValueError(f"unknown response method {method!r}; use auto, modal or direct")
        if compiled.available:
            return "compiled"
        return "direct" if self.hysteretic else "modal"

    # -- operators ---------------------------------------------------------------------------
    def operators(self, k: np.ndarray, b: np.ndarray, eta: np.ndarray) -> tuple:
        """Whitened K̂, Ĥ (or None), B̂ and the floor-force operators P_k, P_b (D, 3, n)."""
        lay = self.layout
        k_hat = lay.c0_hat + contract(k, lay.basis_hat)
        b_hat = lay.b0_hat + contract(b, lay.basis_hat)
        h_hat = None
        k_force = k[..., :3]
        if self.hysteretic:
            h_hat = lay.h0_hat + contract(eta * k, lay.basis_hat)  # all six axes
            k_force = k[..., :3] * (1 + 1j * eta[..., :3])
        # Σ_sa value_sa R_sᵀ e_a ĝ_sa as one product: (D, m·3) @ (m·3, 3·n) → (D, 3, n).
        force_basis = lay.force_basis_hat.reshape(-1, 3 * self.n)
        rows = force_basis.shape[0]  # m·3 (explicit: an empty batch has no -1 to infer)
        pk = (k_force.reshape(len(k), rows) @ force_basis).reshape(len(k), 3, self.n)
        pb = (b[..., :3].reshape(len(b), rows) @ force_basis).reshape(len(b), 3, self.n)
        return k_hat, h_hat, b_hat, pk, pb

    def _batch(self, n_freq: int, method: str = "modal") -> int:
        """Designs per step: work arrays near WORK_BYTES (numpy methods); the compiled
        solve keeps only per-design operators, (3 n² + 6 n) · 8 bytes each."""
        if method == "compiled":
            return max(1, 8 * WORK_BYTES // ((3 * self.n * self.n + 6 * self.n) * 8))
        n_exc = len(self.layout.amplitudes)
        per_design = n_freq * max(n_exc, 1) * max(2 * self.n * 6, self.n * self.n * 2) * 16
        return max(1, WORK_BYTES // per_design)

    def running_batch(self, n_freq: int, n_exc: int) -> int:
        """Designs per step of :meth:`running_vectors`: its work arrays near WORK_BYTES.

        LAPACK's impedances take (F, n, n) complex per design and excitation set; the
        compiled solve only its outputs, two (F, E, 3) complex arrays per design (the vectors
        are made from real and imaginary parts, so about twice that at once).
        """
        if compiled.available and not self.tables.tables:
            per_design = n_freq * n_exc * 3 * 16 * 4
        else:
            per_design = n_freq * n_exc * 2 * self.n**2 * 16
        return max(1, WORK_BYTES // per_design)

    # -- machine excitations -----------------------------------------------------------------
    def responses(
        self, k: np.ndarray, b: np.ndarray, eta: np.ndarray, omega: np.ndarray, method: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """Floor-force ratio and design-point motion per design, frequency and excitation.

        Parameters
        ----------
        k, b, eta : numpy.ndarray
            Per-mount dynamic stiffness (D, m, 6), damping (D, m, 6), loss factor (D, m, 6).
        omega : numpy.ndarray
            Angular frequencies, (F,) [rad/s].
        method : {"modal", "direct"}
            See the module docstring.

        Returns
        -------
        tuple of numpy.ndarray
            |Σ_s f_s| / amplitude [-] and |u(point)| [m] (None without a point), (D, F, E).
        """
        k_hat, h_hat, b_hat, pk, pb = self.operators(k, b, eta)
        if method == "direct":
            return self._direct(k_hat, h_hat, b_hat, pk, pb, omega)
        if method == "compiled":
            lay = self.layout
            operators = _compiled_form(k_hat, h_hat, b_hat, pk, pb)
            force, disp, ok = compiled.direct_responses(
                *operators, lay.point_hat, lay.loads_hat, omega
            )
            force /= lay.amplitudes
        elif h_hat is None:
            force, disp, ok = self._modal_pairs(k_hat, b_hat, pk, pb, omega)
        else:
            force, disp = self._modal_complex(k_hat, h_hat, b_hat, pk, pb, omega)
            ok = np.ones(len(k), dtype=bool)
        if method != "compiled":
            ok &= self._agrees(k_hat, h_hat, b_hat, pk, pb, force, omega)
        bad = ~ok
        if bad.any():
            h_bad = None if h_hat is None else h_hat[bad]
            fd, ud = self._direct(k_hat[bad], h_bad, b_hat[bad], pk[bad], pb[bad], omega)
            force[bad] = fd
            if disp is not None:
                disp[bad] = ud
        return force, disp

    def _modal_pairs(self, k_hat, b_hat, pk, pb, omega):
        """Modal sum of a real state matrix, pole pairs combined (see the module docstring)."""
        lay = self.layout
        n, d = self.n, len(k_hat)
        n_exc = len(lay.amplitudes)
        state = np.zeros((d, 2 * n, 2 * n))
        state[:, :n, :n] = -b_hat
        state[:, :n, n:] = -k_hat
        state[:, n:, :n] = np.eye(n)
        lam, vec = np.linalg.eig(state)  # state z = (ẏ, y): ż = S z + (L⁻¹F, 0)
        lam = lam.astype(complex, copy=False)
        vec = vec.astype(complex, copy=False)
        rhs = np.zeros((2 * n, n_exc))
        rhs[:n] = lay.loads_hat.T
        gains = np.linalg.solve(vec, np.broadcast_to(rhs, (d, *rhs.shape)))  # (d, 2n, E)
        first, second, ok = _pairs(lam)
        ops = (
            [pk, pb]
            if lay.point_hat is None
            else [pk, pb, np.broadcast_to(lay.point_hat, pk.shape)]
        )
        lower = vec[:, n:, :]  # y = Σ_r lower[:, r] q_r, q_r = gain_r / (iΩ − λ_r)
        rows = np.arange(d)[:, None]
        l1, l2 = lam[rows, first], lam[rows, second]  # (d, n)
        g1, g2 = gains[rows, first], gains[rows, second]  # (d, n, E)
        coefficients = []
        for op in ops:
            out = op.real @ lower  # (d, 3, 2n), real operators
            r1 = out[rows, :, first].transpose(0, 2, 1)[..., None] * g1[:, None]  # (d, 3, n, E)
            r2 = out[rows, :, second].transpose(0, 2, 1)[..., None] * g2[:, None]
            a = (r1 + r2).real
            b = (r1 * l2[:, None, :, None] + r2 * l1[:, None, :, None]).real
            coefficients.append((a, b))
        s1 = (l1 + l2).real[:, None, :]
        s2 = (l1 * l2).real[:, None, :]
        w = omega[None, :, None]
        re = s2 - w * w
        im = -w * s1
        den = re * re + im * im
        wr, wi = re / den, -im / den  # 1 / ((λλ' − Ω²) − iΩ(λ + λ')), (d, F, n)
        (ak, bk), (ab, bb) = coefficients[0], coefficients[1]
        # f = Σ_p w_p [(−B_k − Ω² A_b) + iΩ (A_k − B_b)] per output component and excitation
        cols = [-bk, ab, ak - bb]
        if lay.point_hat is not None:
            au, bu = coefficients[2]
            cols += [-bu, au]
        stack = np.concatenate([c.transpose(0, 2, 1, 3).reshape(d, n, -1) for c in cols], axis=2)
        both = np.concatenate([wr, wi], axis=1) @ stack  # (d, 2F, cols · 3E)
        f_count = len(omega)
        block = 3 * n_exc
        wr_s, wi_s = both[:, :f_count], both[:, f_count:]

        def part(mat, j):
            return mat[..., j * block : (j + 1) * block].reshape(d, f_count, 3, n_exc)

        om = omega[None, :, None, None]
        f_re = part(wr_s, 0) - om * om * part(wr_s, 1) - om * part(wi_s, 2)
        f_im = part(wi_s, 0) - om * om * part(wi_s, 1) + om * part(wr_s, 2)
        force = _abs(f_re.swapaxes(2, 3), f_im.swapaxes(2, 3)) / lay.amplitudes
        disp = None
        if lay.point_hat is not None:
            u_re = part(wr_s, 3) - om * part(wi_s, 4)
            u_im = part(wi_s, 3) + om * part(wr_s, 4)
            disp = _abs(u_re.swapaxes(2, 3), u_im.swapaxes(2, 3))
        return force, disp, ok

    def _modal_complex(self, k_hat, h_hat, b_hat, pk, pb, omega):
        """Modal sum over every pole of a complex state matrix (loss factors)."""
        lay = self.layout
        n, d = self.n, len(k_hat)
        n_exc = len(lay.amplitudes)
        state = np.zeros((d, 2 * n, 2 * n), dtype=complex)
        state[:, :n, :n] = -b_hat
        state[:, :n, n:] = -(k_hat + 1j * h_hat)
        state[:, n:, :n] = np.eye(n)
        lam, vec = np.linalg.eig(state)
        rhs = np.zeros((2 * n, n_exc))
        rhs[:n] = lay.loads_hat.T
        gains = np.linalg.solve(vec, np.broadcast_to(rhs, (d, *rhs.shape)))
        lower = vec[:, n:, :]
        inv = 1.0 / (1j * omega[None, :, None] - lam[:, None, :])  # (d, F, 2n)
        iw = (1j * omega)[None, :, None, None]

        def through(op):
            block = np.einsum("dcr,dre->drec", op @ lower, gains).reshape(d, 2 * n, 3 * n_exc)
            return (inv @ block).reshape(d, len(omega), n_exc, 3)

        total = through(pk) + iw * through(pb)
        force = np.linalg.norm(total, axis=-1) / lay.amplitudes
        disp = None
        if lay.point_hat is not None:
            disp = np.linalg.norm(through(np.broadcast_to(lay.point_hat, pk.shape)), axis=-1)
        return force, disp

    def _direct(self, k_hat, h_hat, b_hat, pk, pb, omega):
        """|f| / amplitude and |u(point)| by batched direct solves (Z(Ω) y = L⁻¹F)."""
        lay = self.layout
        n = self.n
        kc = k_hat if h_hat is None else k_hat + 1j * h_hat
        w = omega[None, :, None, None]
        z = kc[:, None] - w**2 * np.eye(n) + 1j * w * b_hat[:, None]  # (d, F, n, n)
        rhs = np.broadcast_to(lay.loads_hat.T, (*z.shape[:2], n, len(lay.amplitudes)))
        y = np.linalg.solve(z, rhs).transpose(0, 1, 3, 2)  # (d, F, E, n)
        total = y @ pk.transpose(0, 2, 1)[:, None] + (1j * omega)[None, :, None, None] * (
            y @ pb.transpose(0, 2, 1)[:, None]
        )
        force = np.linalg.norm(total, axis=-1) / lay.amplitudes
        disp = None if lay.point_hat is None else np.linalg.norm(y @ lay.point_hat.T, axis=-1)
        return force, disp

    def _agrees(self, k_hat, h_hat, b_hat, pk, pb, force, omega) -> np.ndarray:
        """Designs whose modal force at its worst speed agrees with a direct solve."""
        lay = self.layout
        d = len(k_hat)
        flat = force.reshape(d, -1)
        worst = np.argmax(np.where(np.isfinite(flat), flat, np.inf), axis=1)
        freq, exc = np.unravel_index(worst, force.shape[1:])
        w = omega[freq]
        kc = k_hat if h_hat is None else k_hat + 1j * h_hat
        z = kc - (w**2)[:, None, None] * np.eye(self.n) + 1j * w[:, None, None] * b_hat
        y = np.linalg.solve(z, lay.loads_hat[exc][..., None])[..., 0]  # (d, n)
        total = np.einsum("dbi,di->db", pk, y) + 1j * w[:, None] * np.einsum("dbi,di->db", pb, y)
        direct = np.linalg.norm(total, axis=1) / lay.amplitudes[exc]
        modal = flat[np.arange(d), worst]
        return (np.abs(modal - direct) <= CHECK_RTOL * np.abs(direct)) & np.isfinite(modal)

    # -- frequency-dependent mounts ----------------------------------------------------------
    def mount_coefficients(
        self,
        choice: np.ndarray,
        k: np.ndarray,
        b: np.ndarray,
        eta: np.ndarray,
        factor: np.ndarray,
        omega: np.ndarray,
    ) -> np.ndarray:
        """Complex dynamic stiffness of every mount axis at every frequency, (D, F, m, 6).

        Every axis k(1 + iη) + iΩb; a tabled type's translational
        values are taken from its table at Ω (stiffness times the design's scale factor).
        """
        w = omega[None, :, None, None]
        z = np.empty((len(k), len(omega), k.shape[1], 6), dtype=complex)
        z = (k * (1 + 1j * eta))[:, None].astype(complex) + 1j * w * b[:, None]
        for (s, t), table in self.tables.tables.items():
            sel = np.flatnonzero(choice[:, s] == t)
            if sel.size:
                kt, et, bt = table.at(omega / (2 * np.pi))  # (F, 3) each
                z[sel, :, s, :3] = (
                    factor[sel, s, None, None] * kt[None] * (1 + 1j * et[None])
                    + 1j * omega[None, :, None] * bt[None]
                )
        return z

    def tabled(self, coefficients: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """|f| / amplitude and |u(point)| by direct solves with per-frequency mount values.

        Parameters
        ----------
        coefficients : numpy.ndarray
            From :meth:`mount_coefficients`, (D, F, m, 6).
        omega : numpy.ndarray
            (F,) [rad/s].
        """
        lay = self.layout
        total, motion = self.vectors(coefficients, omega, lay.loads_hat)
        force = np.linalg.norm(total, axis=-1) / lay.amplitudes  # (D, F, E)
        disp = None if motion is None else np.linalg.norm(motion, axis=-1)
        return force, disp

    def vectors(
        self, coefficients: np.ndarray, omega: np.ndarray, loads_hat: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Complex total floor force and design-point motion by direct solves.

        Parameters
        ----------
        coefficients : numpy.ndarray
            From :meth:`mount_coefficients`, (D, F, m, 6).
        omega : numpy.ndarray
            (F,) [rad/s].
        loads_hat : numpy.ndarray
            Whitened loads L⁻¹q, real or complex (a rotating unbalance), (E, n).

        Returns
        -------
        tuple of numpy.ndarray
            Σ_s f_s, (D, F, E, 3) [N per unit load], and u(point), (D, F, E, 3) [m per unit
            load] (None without a design point).
        """
        lay = self.layout
        z = self._impedance(coefficients, omega)
        rhs = np.broadcast_to(loads_hat.T, (*z.shape[:2], self.n, len(loads_hat)))
        y = np.linalg.solve(z, rhs)  # (D, F, n, E)
        p = np.einsum("dfsa,sabi->dfbi", coefficients[..., :3], lay.force_basis_hat)
        total = (p @ y).swapaxes(2, 3)
        motion = None if lay.point_hat is None else (lay.point_hat @ y).swapaxes(2, 3)
        return total, motion

    def running_vectors(
        self,
        choice: np.ndarray,
        k: np.ndarray,
        b: np.ndarray,
        eta: np.ndarray,
        factor: np.ndarray,
        omega: np.ndarray,
        loads_hat: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """Σ_s f_s and u(point) as complex vectors (as :meth:`vectors`), by the fastest exact
        method: designs without frequency tables by the compiled verified solve where numba
        is installed (any that fails its backward-error check, and every tabled design, by
        LAPACK through :meth:`vectors`).

        Parameters
        ----------
        choice, k, b, eta, factor
            As for :meth:`mount_coefficients`, (D, m) and (D, m, 6).
        omega : numpy.ndarray
            (F,) [rad/s].
        loads_hat : numpy.ndarray
            Whitened loads, real or complex, (E, n).

        Returns
        -------
        tuple of numpy.ndarray
            (D, F, E, 3) each [N, m per unit load]; the motion is None without a point.
        """
        if not compiled.available:
            return self._coefficient_vectors(choice, k, b, eta, factor, omega, loads_hat)
        lay = self.layout
        n_exc = len(loads_hat)
        total = np.empty((len(k), len(omega), n_exc, 3), dtype=complex)
        motion = None if lay.point_hat is None else np.empty_like(total)
        fast = np.flatnonzero(~self.tables.has_table(choice).any(axis=1))
        operators = _compiled_form(*self.operators(k[fast], b[fast], eta[fast]))
        total[fast], moved, ok = compiled.direct_vectors(
            *operators, lay.point_hat, loads_hat, omega
        )
        if motion is not None:
            motion[fast] = moved
        redo = np.setdiff1d(np.arange(len(k)), fast[ok])
        if redo.size:
            total[redo], moved = self._coefficient_vectors(
                choice[redo], k[redo], b[redo], eta[redo], factor[redo], omega, loads_hat
            )
            if motion is not None:
                motion[redo] = moved
        return total, motion

    def _coefficient_vectors(self, choice, k, b, eta, factor, omega, loads_hat):
        """:meth:`vectors` with the mounts' values at every frequency (tables included): the
        LAPACK path of :meth:`running_vectors`, arguments as there."""
        z = self.mount_coefficients(choice, k, b, eta, factor, omega)
        return self.vectors(z, omega, loads_hat)

    def _impedance(self, coefficients: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """Ẑ(Ω) = Ĉ₀ + iĤ₀ − Ω²I + iΩB̂₀ + Σ_sa z_sa ĝ_saᵀĝ_sa, (D, F, n, n)."""
        lay = self.layout
        w = omega[:, None, None]
        fixed = lay.c0_hat + 1j * lay.h0_hat - w**2 * np.eye(self.n) + 1j * w * lay.b0_hat
        return fixed[None] + contract(coefficients, lay.basis_hat)

    # -- floor excitations -------------------------------------------------------------------
    def floor_motion(self, case, coefficients: np.ndarray, omega: np.ndarray) -> np.ndarray:
        """|u(point)| per unit floor motion of one floor excitation, (D, F) [-].

        The floor moves by d·u_f(Ω) with a delay τ_s at each mount (travelling wave); mount
        s then loads the machine by G_sᵀ diag(z_s) R_s d u_f e^{−iΩτ_s}.
        """
        lay = self.layout
        delays = mount_phase_lags(lay.model, case.wave_direction, case.wave_speed)
        local = np.einsum("sab,b->sa", lay.axes, case.direction)  # R_s d, (m, 3)
        vectors = (lay.jacobians[:, :3] * local[:, :, None]) @ lay.whiten.T  # (m, 3, n)
        phase = np.exp(-1j * omega[:, None] * delays[None, :])  # (F, m)
        load = np.einsum("dfsa,san,fs->dfn", coefficients[..., :3], vectors, phase)
        y = np.linalg.solve(self._impedance(coefficients, omega), load[..., None])[..., 0]
        return np.linalg.norm(y @ lay.point_hat.T, axis=-1)
