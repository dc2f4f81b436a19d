"""The kernel's assembly (:mod:`mountopt.dynamics.assembly`) written in CasADi.

For a kernel :class:`~mountopt.dynamics.Model` and a set of *free* mounts, the stiffness,
damping, static state, floor-force ratio and a whitened frequency-limit matrix become CasADi
functions of the free mounts' positions p (3 per mount) [m], local stiffnesses k (3 per mount,
along the mount's local axes) [N/m], local damping b (3 per mount) [N s/m] and, for mounts
that may tilt, their angles t [rad]. Every other element — joints, the other mounts, and the
rotational stiffness and damping of the free mounts that do not tilt, which do not depend on
position — is a constant taken from the model; a tilting mount's rotational stiffness turns
with its axes.

The free mounts' deformation is e_s = G_s(p) δ with G_s = R_s [E3 | −[r]×], r = P_s − C_body,
restricted to the kept coordinates (the kernel's :meth:`Model.element_jacobians`), so
C(p, k) = C₀ + Σ_s G_sᵀ diag(k_s) G_s and B(p, b) = B₀ + Σ_s G_sᵀ diag(b_s) G_s (eq. 9).

Exact reduction. The free mounts touch only the coordinates of the bodies they sit on (the
*design coordinates* D; the others are I). Every block of the dynamic stiffness
Z(Ω) = C + iH − Ω²M + iΩB outside D×D is a constant, so the receptance solve is condensed
exactly onto D with numpy, once per frequency:
S(Ω) = Z_DD − Z_DI Z_II⁻¹ Z_ID, q(Ω) = Q_D − Z_DI Z_II⁻¹ Q_I, δ_D = S⁻¹ q,
δ_I = Z_II⁻¹ (Q_I − Z_ID δ_D). The symbolic solve is then at most 6×6 complex (12×12 real) per
frequency and design body, whatever the number of bodies. The static state is condensed the
same way. This is Gaussian elimination in a different order, not an approximation.

The symbolic package (this module, its algebra and the programs built on it) is the only part
of mountopt that imports CasADi.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import casadi as ca
import numpy as np
import scipy.linalg

from ..dynamics.assembly import Model, element_sum
from .algebra import complex_symmetric_solve, selection, skew, solve_scaled

__all__ = ["SymbolicMounts"]


def _checked_free(model: Model, free: Sequence[int], tilt_axes) -> tuple[int, ...]:
    """``free`` as a tuple of distinct mount indices of ``model`` (ValueError otherwise), with
    one tilt axis (or None) per free mount when ``tilt_axes`` is given."""
    free = tuple(int(s) for s in free)
    if not free:
        raise ValueError("free must name at least one mount")
    if len(set(free)) != len(free):
        raise ValueError(f"free mounts must be distinct, got {free}")
    for s in free:
        if not 0 <= s < len(model.elements) or not model.elements[s].is_mount:
            raise ValueError(f"free index {s} is not a mount of the model")
    if tilt_axes is not None and len(tilt_axes) != len(free):
        raise ValueError(f"tilt_axes needs one entry per free mount ({len(free)})")
    return free


class SymbolicMounts:
    """CasADi functions of the free mounts' design variables, mirroring the numpy kernel.

    Parameters
    ----------
    model : Model
        The kernel model; its values are the constants (and the nominal design).
    free : sequence of int
        Indices into ``model.elements`` of the mounts (``second_body is None``) whose position,
        local stiffness and local damping are variables. Their local axes stay fixed unless
        `tilt_axes` is given.
    tilt_axes : sequence of (numpy.ndarray or None), optional
        Per free mount, the axis its local axes may turn about (None: fixed axes). Then every
        function below takes the tilt angles t (one per free mount, relative to the model's
        axes, [rad]) as a last input, and the free mounts' axes are R_s(t_s) = R_s Rot(a_s,
        t_s)ᵀ (:func:`mountopt.dynamics.inclination.tilted_axes`, Rodrigues' formula). The
        floor-force functions take them after (p, k, b): the free mounts' force
        R_s(t)ᵀ diag(z_s) G_s(p, t) δ and the stiffness follow the angle.

    Attributes
    ----------
    stiffness : casadi.Function
        ``(p, k) -> C``, the stiffness matrix on the kept coordinates, shape (n, n) [N/m, ...].
    damping : casadi.Function
        ``(p, b) -> B``, shape (n, n) [N s/m, ...].
    static : casadi.Function
        ``(p, k) -> (delta, load)``: static coordinates under gravity, C δ = F_g, shape (n,)
        [m, rad], and each free mount's load along its local y axis, positive in compression,
        −k_y (G_s δ)_y, shape (m,) [N].
    compression : casadi.Function
        ``(p, k) -> c``: static compression along the local y axis of every mount of the model
        (``model.mounts`` order), positive when compressed, shape (n_mounts,) [m].

    Notes
    -----
    p, k and b stack the free mounts in the order of ``free``: p = (x₁, y₁, z₁, x₂, ...) [m],
    k = (k_x1, k_y1, k_z1, ...) [N/m], b likewise [N s/m]. Loss factors (hysteretic damping) of
    every element are taken from the model; a free mount's hysteretic stiffness is η_s k_s.
    """

    def __init__(
        self,
        model: Model,
        free: Sequence[int],
        tilt_axes: Sequence[np.ndarray | None] | None = None,
    ):
        free = _checked_free(model, free, tilt_axes)
        self.model = model
        self.free = free
        self.tilt_axes = None if tilt_axes is None else tuple(tilt_axes)
        self._split_coordinates()
        self._constants()
        self._symbols()
        self._g_free = [self._on_design(j, translations=True) for j in range(len(free))]
        self._free_sums()
        scatter = selection(model.n_dofs, self.design_coordinates)
        self._build_matrices(scatter)
        self._build_static(scatter)

    # -------------------------------------------------------------------------- the steps
    def _split_coordinates(self) -> None:
        """The design bodies (those the free mounts stand on), their kept coordinates and the
        others (condensed out numerically)."""
        model = self.model
        body_of = model.kept // 6
        self.design_bodies: tuple[int, ...] = tuple(
            sorted({model.elements[s].first_body for s in self.free})
        )
        #: Indices (into the kept coordinates) of the coordinates of the design bodies.
        self.design_coordinates = np.flatnonzero(np.isin(body_of, self.design_bodies))
        #: The remaining kept coordinates, condensed out numerically.
        self.other_coordinates = np.flatnonzero(~np.isin(body_of, self.design_bodies))

    def _constants(self) -> None:
        """C₀, B₀, H₀ of every element but the free mounts' symbolic parts, the tilting
        mounts' rotational values, the mass, gravity and the nominal design."""
        model, free = self.model, self.free
        elements = model.elements
        k6 = np.array([e.stiffness6 for e in elements])
        b6 = np.array([e.damping6 for e in elements])
        eta6 = np.array([e.loss_factor6 for e in elements])
        h6 = eta6 * k6  # translational and rotational stiffness alike
        turning = [j for j in range(len(free)) if self._turns(j)]
        #: Rotational (stiffness, damping, hysteretic) of each tilting free mount, (3,) each:
        #: their axes turn with the angle, so that part is symbolic too.
        self._rotational = {
            j: (k6[free[j], 3:].copy(), b6[free[j], 3:].copy(), h6[free[j], 3:].copy())
            for j in turning
        }
        for values in (k6, b6, h6):
            values[list(free), :3] = 0.0  # the free mounts' translational part is symbolic
            values[[free[j] for j in turning], 3:] = 0.0
        self._c0 = element_sum(model, k6)
        self._b0 = element_sum(model, b6)
        self._h0 = element_sum(model, h6)
        self._mass = model.mass_matrix()
        self._gravity = model.gravity_load()
        self._mount_rows = [i for i, e in enumerate(elements) if e.is_mount]
        self._fixed_mounts = [i for i in self._mount_rows if i not in free]
        self._eta_free = eta6[list(free), :3]
        #: Nominal design taken from the model: positions, stiffness, damping, shape (m, 3).
        self.positions0 = np.array([elements[s].position for s in free])
        self.stiffness0 = np.array([elements[s].stiffness for s in free])
        self.damping0 = np.array([elements[s].damping for s in free])
        # Diagonal scaling of the symbolic solves: mass whitening of the design block.
        self._scale = 1.0 / np.sqrt(np.diag(self._mass)[self.design_coordinates])
        self._points: dict[tuple, ca.Function] = {}
        self._terms: ca.Function | None = None

    def _symbols(self) -> None:
        """The design variables p, k, b (3 per free mount) and t (1 per free mount)."""
        m = len(self.free)
        self.p = ca.SX.sym("p", 3 * m)
        self.k = ca.SX.sym("k", 3 * m)
        self.b = ca.SX.sym("b", 3 * m)
        self.t = ca.SX.sym("t", m)
        #: Inputs after (p, k) or (p, b): the angles t when the model is tilted.
        self._angle_inputs = [] if self.tilt_axes is None else [self.t]
        self._angle_names = [] if self.tilt_axes is None else ["t"]

    def _turns(self, j: int) -> bool:
        """Whether free mount j may tilt."""
        return self.tilt_axes is not None and self.tilt_axes[j] is not None

    def _on_design(self, j: int, translations: bool) -> ca.SX:
        """Free mount j's Jacobian on the design coordinates, (3, n_D): R_s [E3 | −[r]×]
        (``translations``, r = p_j − C_body) or R_s [0 | E3] (its rotational part)."""
        model = self.model
        body = model.elements[self.free[j]].first_body
        if translations:
            r = self.p[3 * j : 3 * j + 3] - ca.DM(model.bodies[body].cog)
            local = ca.horzcat(ca.DM.eye(3), -skew(r))
        else:
            local = ca.horzcat(ca.DM.zeros(3, 3), ca.DM.eye(3))
        g_body = ca.mtimes(self._free_axes(j), local)
        position_in_d = {int(c): a for a, c in enumerate(self.design_coordinates)}
        g = ca.SX.zeros(3, len(self.design_coordinates))
        for col in range(0 if translations else 3, 6):
            index = np.flatnonzero(model.kept == 6 * body + col)
            if index.size:
                g[:, position_in_d[int(index[0])]] = g_body[:, col]
        return g

    def _free_sums(self) -> None:
        """K_f, B_f, H_f: the free mounts' symbolic share on the design coordinates, their
        turning rotational stiffness included."""
        self._kf = self._free_sum(self.k)
        self._bf = self._free_sum(self.b)
        self._hf = self._free_sum(self.k * ca.DM(self._eta_free.ravel()))
        for j, values in self._rotational.items():  # R_s(t) [0 | E3] on the body's rotations
            g = self._on_design(j, translations=False)
            k_r, b_r, h_r = (ca.diag(ca.DM(v)) for v in values)
            self._kf += ca.mtimes([g.T, k_r, g])
            self._bf += ca.mtimes([g.T, b_r, g])
            self._hf += ca.mtimes([g.T, h_r, g])

    def _build_matrices(self, scatter: ca.DM) -> None:
        """The ``stiffness`` and ``damping`` functions on the kept coordinates."""
        c_full = ca.DM(self._c0) + ca.mtimes([scatter, self._kf, scatter.T])
        b_full = ca.DM(self._b0) + ca.mtimes([scatter, self._bf, scatter.T])
        extra, names = self._angle_inputs, self._angle_names
        self.stiffness = ca.Function(
            "stiffness", [self.p, self.k, *extra], [c_full], ["p", "k", *names], ["C"]
        )
        self.damping = ca.Function(
            "damping", [self.p, self.b, *extra], [b_full], ["p", "b", *names], ["B"]
        )

    # ----------------------------------------------------------------------------- helpers
    def _free_axes(self, j: int) -> ca.SX:
        """Local axes of free mount j: fixed, or R Rot(a, t_j)ᵀ when it may tilt."""
        axes = ca.DM(self.model.elements[self.free[j]].axes)
        axis = None if self.tilt_axes is None else self.tilt_axes[j]
        if axis is None:
            return ca.SX(axes)
        a = np.asarray(axis, dtype=float)
        a = a / np.linalg.norm(a)
        angle = self.t[j]
        rotation = (
            ca.cos(angle) * ca.DM.eye(3)
            + ca.sin(angle) * skew(ca.SX(ca.DM(a)))
            + (1 - ca.cos(angle)) * ca.DM(np.outer(a, a))
        )
        return ca.mtimes(axes, rotation.T)

    @property
    def tilted(self) -> bool:
        """True when the free mounts' angles are variables (``tilt_axes`` given)."""
        return self.tilt_axes is not None

    @property
    def n_free(self) -> int:
        """Number of free mounts m."""
        return len(self.free)

    @property
    def condensed(self) -> bool:
        """True when coordinates outside the design bodies are condensed out."""
        return len(self.other_coordinates) > 0

    def _free_sum(self, values: ca.SX) -> ca.SX:
        """Σ_s G_s(p)ᵀ diag(values_s) G_s(p) over the free mounts, shape (n_D, n_D)."""
        n_d = len(self.design_coordinates)
        total = ca.SX.zeros(n_d, n_d)
        for j, g in enumerate(self._g_free):
            total += ca.mtimes([g.T, ca.diag(values[3 * j : 3 * j + 3]), g])
        return total

    def _blocks(self, matrix: np.ndarray):
        d, i = self.design_coordinates, self.other_coordinates
        return (
            matrix[np.ix_(d, d)],
            matrix[np.ix_(d, i)],
            matrix[np.ix_(i, d)],
            matrix[np.ix_(i, i)],
        )

    # ------------------------------------------------------------------------------ static
    def _build_static(self, scatter: ca.DM) -> None:
        d_idx, i_idx = self.design_coordinates, self.other_coordinates
        n = self.model.n_dofs
        c_dd, c_di, c_id, c_ii = self._blocks(self._c0)
        g_d, g_i = self._gravity[d_idx], self._gravity[i_idx]
        if len(i_idx):
            try:
                factor = scipy.linalg.cho_factor(c_ii)
            except np.linalg.LinAlgError:
                raise ValueError(
                    "the coordinates outside the free mounts' bodies are not held elastically "
                    "(their stiffness block is singular): the model is under-supported"
                ) from None
            x_stat = scipy.linalg.cho_solve(factor, c_id)
            y_stat = scipy.linalg.cho_solve(factor, g_i)
            reduced = c_dd - c_di @ x_stat
            reduced = 0.5 * (reduced + reduced.T)
            g_red = g_d - c_di @ y_stat
        else:
            x_stat = np.zeros((0, len(d_idx)))
            y_stat = np.zeros(0)
            reduced, g_red = c_dd, g_d
        stiff = ca.DM(reduced) + self._kf
        delta_d = solve_scaled(stiff, ca.DM(g_red), self._scale)
        delta = ca.mtimes(scatter, delta_d)
        if len(i_idx):
            delta_i = ca.DM(y_stat) - ca.mtimes(ca.DM(x_stat), delta_d)
            delta = delta + ca.mtimes(selection(n, i_idx), delta_i)
        loads = []
        free_compression = {}
        for j, g in enumerate(self._g_free):
            e_y = ca.mtimes(g[1, :], delta_d)
            free_compression[self.free[j]] = -e_y
            loads.append(-self.k[3 * j + 1] * e_y)
        jac = self.model.element_jacobians
        compression = [
            free_compression[s] if s in free_compression else -ca.mtimes(ca.DM(jac[s, 1]).T, delta)
            for s in self._mount_rows
        ]
        extra, names = self._angle_inputs, self._angle_names
        self.static = ca.Function(
            "static",
            [self.p, self.k, *extra],
            [delta, ca.vertcat(*loads)],
            ["p", "k", *names],
            ["delta", "load"],
        )
        self.compression = ca.Function(
            "compression",
            [self.p, self.k, *extra],
            [ca.vertcat(*compression)],
            ["p", "k", *names],
            ["c"],
        )

    # --------------------------------------------------------------------------- frequency
    def frequency_slack(self, omega_max: float) -> ca.Function:
        """Whitened matrix A(p, k), symmetric, with A ⪰ 0 ⇔ every suspension mode ≤ ω_max.

        Single design body with no other coordinates: A = I − Wᵀ C W / ω_max², W = L_M⁻ᵀ
        (Cholesky of M), whose eigenvalues are 1 − ω_r²/ω_max².

        One design body among others: static condensation at λ = ω_max². With K(λ) = C − λM,
        b the design body's coordinates and i the rest, S(λ) = K_bb − K_bi K_ii⁻¹ K_ib; when
        K_ii(λ) ≻ 0 (the modes with body b clamped lie above ω_max, checked here), Sylvester's
        law of inertia makes the number of natural frequencies below ω_max equal to the number
        of negative eigenvalues of S, so "the n_b suspension modes are ≤ ω_max and all others
        above" ⇔ −S ⪰ 0. A = −Wᵀ S W / ω_max² with W from chol(M_bb). The mounts enter only
        K_bb, so K_bi K_ii⁻¹ K_ib is a numpy constant.

        Free mounts on several bodies: A = I − Wᵀ C W / ω_max² over all coordinates, which then
        bounds **every** mode of the model, internal (joint) modes included.

        Parameters
        ----------
        omega_max : float
            Highest allowed suspension frequency ω_max [rad/s].

        Returns
        -------
        casadi.Function
            ``(p, k) -> A``, shape (n_b, n_b) or (n, n) [-].

        Raises
        ------
        ValueError
            When a clamped internal mode lies at or below ω_max (the condensation is invalid).
        """
        lam = float(omega_max) ** 2
        if lam <= 0.0:
            raise ValueError("omega_max must be positive")
        d_idx, i_idx = self.design_coordinates, self.other_coordinates
        n = self.model.n_dofs
        if len(self.design_bodies) == 1 and len(i_idx):
            k0 = self._c0 - lam * self._mass
            _, k_di, k_id, k_ii = self._blocks(k0)
            m_ii = self._mass[np.ix_(i_idx, i_idx)]
            clamped = scipy.linalg.eigh(self._c0[np.ix_(i_idx, i_idx)], m_ii, eigvals_only=True)
            if clamped[0] <= lam:
                raise ValueError(
                    f"an internal mode with body {self.design_bodies[0]} clamped lies at "
                    f"{np.sqrt(max(clamped[0], 0.0)) / (2 * np.pi):.4g} Hz, not above "
                    f"omega_max = {omega_max / (2 * np.pi):.4g} Hz: static condensation onto "
                    "the mounted body does not count the suspension modes"
                )
            coupling = k_di @ np.linalg.solve(k_ii, k_id)
            coupling = 0.5 * (coupling + coupling.T)
            m_dd = self._mass[np.ix_(d_idx, d_idx)]
            whitening = scipy.linalg.solve_triangular(
                np.linalg.cholesky(m_dd), np.eye(len(d_idx)), lower=True
            ).T  # W = L⁻ᵀ
            schur = ca.DM(self._c0[np.ix_(d_idx, d_idx)] - lam * m_dd - coupling) + self._kf
            w = ca.DM(whitening)
            slack = -ca.mtimes([w.T, schur, w]) / lam
        else:
            whitening = scipy.linalg.solve_triangular(
                np.linalg.cholesky(self._mass), np.eye(n), lower=True
            ).T
            w = ca.DM(whitening)
            c_full = self.stiffness(self.p, self.k, *self._angle_inputs)
            slack = ca.DM.eye(n) - ca.mtimes([w.T, c_full, w]) / lam
        return ca.Function(
            "frequency_slack",
            [self.p, self.k, *self._angle_inputs],
            [slack],
            ["p", "k", *self._angle_names],
            ["A"],
        )

    # -------------------------------------------------------------------------- floor force
    def floor_force_ratio(
        self,
        load: np.ndarray,
        amplitude: float,
        omega: np.ndarray,
        method: Literal["ldl", "qr"] = "ldl",
    ) -> ca.Function:
        """Ratio of the total floor force to the excitation amplitude on a frequency grid.

        |Σ_s f_s(Ω)| / amplitude over **all** mounts of the model (free and fixed), with
        f_s = R_sᵀ (k_s (1 + iη_s) + iΩ b_s) e_s, e_s = G_s δ(Ω) and
        δ(Ω) = (C + iH − Ω²M + iΩB)⁻¹ Q. The complex system is the real 2n system
        [[C − Ω²M, −(ΩB + H)], [ΩB + H, C − Ω²M]] [x_r; x_i] = [Re Q; Im Q] (H = 0 without
        loss factors), here on the exactly condensed design coordinates (module notes).

        Parameters
        ----------
        load : numpy.ndarray
            Generalised load Q, shape (n,) [N, N m] (e.g. :meth:`Model.point_load`).
        amplitude : float
            Excitation amplitude the ratio refers to [N].
        omega : numpy.ndarray
            Angular frequencies Ω, shape (nf,) [rad/s].
        method : {"ldl", "qr"}
            How the real 2n system is solved symbolically. ``"ldl"``: its block structure is
            a complex-symmetric matrix S = S_r + iS_i; factorise S = L D Lᵀ in real
            arithmetic on (real, imaginary) pairs, with a symmetric pivot order chosen per
            frequency at the model's nominal design (about 8× fewer operations, and so
            cheaper derivatives, than a dense QR); without pivoting it is backward stable
            when the real or the imaginary part (ΩB + H) is definite, i.e. with damping on
            every coordinate or above all natural frequencies. ``"qr"``: CasADi's dense
            symbolic solve (QR) of the 2n × 2n real matrix, for undamped models.

        Returns
        -------
        casadi.Function
            ``(p, k, b) -> (ratio, ratio_sq)`` (``(p, k, b, t)`` when tilted), each shape
            (nf,) [-]; use the squared ratio (smooth) in optimisation.
        """
        if method not in ("ldl", "qr"):
            raise ValueError(f"method must be 'ldl' or 'qr', got {method!r}")
        packed = self.floor_force_data(load, amplitude, omega)
        groups: dict[tuple[int, ...], list[int]] = {}
        for index in range(packed.shape[1]):
            order = self.pivot_order(packed[:, index]) if method == "ldl" else ()
            groups.setdefault(order, []).append(index)
        p, k, b = (ca.MX.sym(name, 3 * self.n_free) for name in ("p", "k", "b"))
        angles = self._angle_symbols()
        parts, positions = [], []
        for order, members in groups.items():
            mapped = self.floor_force_map(len(members), method, order)
            parts.append(mapped(p, k, b, *angles, ca.DM(packed[:, members])))
            positions.extend(members)
        ratio_sq = ca.vertcat(*parts)[[int(i) for i in np.argsort(positions)]]
        return ca.Function(
            "floor_force_ratio",
            [p, k, b, *angles],
            [ca.sqrt(ratio_sq), ratio_sq],
            ["p", "k", "b", *self._angle_names],
            ["ratio", "ratio_sq"],
        )

    def _angle_symbols(self) -> list[ca.MX]:
        """[t] (MX, one angle per free mount) when the model is tilted, else []."""
        return [ca.MX.sym("t", self.n_free)] if self.tilted else []

    def floor_force_data(
        self,
        load: np.ndarray,
        amplitude: float,
        omega: np.ndarray,
        scale: np.ndarray | None = None,
    ) -> np.ndarray:
        """Numeric constants of :meth:`floor_force_map`, one column per frequency.

        Parameters
        ----------
        load : numpy.ndarray
            Generalised load Q, shape (n,) [N, N m], real or complex (a rotating unbalance's
            two components in quadrature).
        amplitude : float
            Excitation amplitude [N].
        omega : numpy.ndarray
            Angular frequencies, shape (nf,) [rad/s].
        scale : numpy.ndarray, optional
            A factor per frequency on the load (an amplitude over speed), shape (nf,) [-];
            default 1.

        Returns
        -------
        numpy.ndarray
            Shape (n_data, nf): per frequency Ω and the condensed constants (see
            :meth:`_frequency_data`) for the load Q · scale / amplitude.
        """
        load = np.asarray(load).reshape(-1)
        load = load.astype(complex if np.iscomplexobj(load) else float)
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        if load.shape != (self.model.n_dofs,):
            raise ValueError(f"load must have shape ({self.model.n_dofs},)")
        if not amplitude > 0.0:
            raise ValueError("amplitude must be positive")
        factor = np.ones(len(omega)) if scale is None else np.asarray(scale, dtype=float)
        if factor.shape != omega.shape or not np.all(np.isfinite(factor)):
            raise ValueError("scale must be finite, one value per frequency")
        unit_load = load / amplitude  # q and f_b are linear in the load, S_c and F_a are not
        return np.column_stack(
            [self._frequency_data(unit_load * a, w) for a, w in zip(factor, omega, strict=True)]
        )

    def floor_force_map(
        self,
        count: int,
        method: Literal["ldl", "qr"] = "ldl",
        order: Sequence[int] | None = None,
        gram: bool = False,
    ) -> ca.Function:
        """Squared floor-force ratio at ``count`` frequencies given as data (a parameter).

        With ``gram``, the output is instead the Gram entries (p·p, q·q, p·q) of the total
        force F = p + iq, shape (3, count): the peak over a cycle max_t |Re(F e^{iωt})| is
        √λ_max([[p·p, p·q], [p·q, q·q]]) (:func:`mountopt.dynamics.excitation.peak_force`).

        Parameters
        ----------
        count : int
            Number of columns of data.
        method : {"ldl", "qr"}
            Symbolic solve (see :meth:`floor_force_ratio`).
        order : sequence of int, optional
            Pivot order of ``"ldl"`` (default: the coordinates' order).

        Returns
        -------
        casadi.Function
            ``(p, k, b, data) -> ratio_sq`` (``(p, k, b, t, data)`` when tilted) with data
            from :meth:`floor_force_data` (n_data, count); ratio_sq shape (count,) [-].
        """
        n_d = len(self.design_coordinates)
        order = tuple(range(n_d)) if order is None or method == "qr" else tuple(order)
        point = self._force_point(order if method == "ldl" else (), method, gram)
        p, k, b = (ca.MX.sym(name, 3 * self.n_free) for name in ("p", "k", "b"))
        angles = self._angle_symbols()
        data = ca.MX.sym("data", point.size1_in(6), count)
        terms = self._design_terms()(p, k, b, *angles)
        mapped = point.map(count) if count > 1 else point
        ratio_sq = mapped(*terms, data)
        ratio_sq = ratio_sq if gram else ratio_sq.T
        return ca.Function(
            "floor_force_map",
            [p, k, b, *angles, data],
            [ratio_sq],
            ["p", "k", "b", *self._angle_names, "data"],
            ["ratio_sq"],
        )

    def _frequency_data(self, load: np.ndarray, omega: float) -> np.ndarray:
        """The numeric (condensed) constants of one frequency, packed for :meth:`_force_point`.

        [Ω, Re S_c, Im S_c, Re q, Im q, Re F_a, Im F_a, Re f_b, Im f_b], with S_c the condensed
        constant dynamic stiffness (n_D, n_D), q the condensed load (n_D), and the total force
        of the fixed mounts written as F_a δ_D + f_b (F_a (3, n_D), f_b (3)); column-major.
        """
        d_idx, i_idx = self.design_coordinates, self.other_coordinates
        n_d = len(d_idx)
        jac = self.model.element_jacobians[:, :3]
        z0 = self._c0 + 1j * self._h0 - omega**2 * self._mass + 1j * omega * self._b0
        force_map = np.zeros((3, self.model.n_dofs), dtype=complex)
        for s in self._fixed_mounts:
            e = self.model.elements[s]
            dyn = e.stiffness * (1.0 + 1j * e.loss_factor) + 1j * omega * e.damping
            force_map += e.axes.T @ (dyn[:, None] * jac[s])
        z_dd, z_di, z_id, z_ii = self._blocks(z0)
        if len(i_idx):
            solved = np.linalg.solve(z_ii, np.column_stack([z_id, load[i_idx]]))
            x_dyn, y_dyn = solved[:, :n_d], solved[:, n_d]
            reduced = z_dd - z_di @ x_dyn
            q = load[d_idx] - z_di @ y_dyn
            f_a = force_map[:, d_idx] - force_map[:, i_idx] @ x_dyn
            f_b = force_map[:, i_idx] @ y_dyn
        else:
            reduced, q = z_dd, load[d_idx].astype(complex)
            f_a, f_b = force_map[:, d_idx], np.zeros(3, dtype=complex)
        return np.concatenate(
            [
                [omega],
                reduced.real.ravel(order="F"),
                reduced.imag.ravel(order="F"),
                q.real,
                q.imag,
                f_a.real.ravel(order="F"),
                f_a.imag.ravel(order="F"),
                f_b.real,
                f_b.imag,
            ]
        )

    def pivot_order(self, data: np.ndarray) -> tuple[int, ...]:
        """Greedy symmetric pivot order of the whitened S(Ω) at the nominal design.

        Parameters
        ----------
        data : numpy.ndarray
            One column of :meth:`floor_force_data`.
        """
        n_d = len(self.design_coordinates)
        omega = data[0]
        c_re = data[1 : 1 + n_d * n_d].reshape(n_d, n_d, order="F")
        c_im = data[1 + n_d * n_d : 1 + 2 * n_d * n_d].reshape(n_d, n_d, order="F")
        nominal = (self.positions0.ravel(), self.stiffness0.ravel(), self.damping0.ravel())
        if self.tilted:  # the angles are relative to the model's axes: 0 is the model
            nominal = (*nominal, np.zeros(self.n_free))
        kf, hf, bf = (np.array(t) for t in self._design_terms()(*nominal)[:3])
        w = self._scale
        matrix = ((c_re + kf) + 1j * (c_im + hf + omega * bf)) * np.outer(w, w)
        remaining, order = list(range(n_d)), []
        while remaining:
            best = max(remaining, key=lambda i: abs(matrix[i, i]))
            order.append(best)
            remaining.remove(best)
            pivot = matrix[best, best]
            if pivot != 0.0:
                column = matrix[:, best].copy()
                matrix = matrix - np.outer(column, column) / pivot
        return tuple(order)

    def _design_terms(self) -> ca.Function:
        """(p, k, b[, t]) -> (K_f, H_f, B_f, P_k, P_h, P_b): the free mounts' share (cached).

        K_f, H_f, B_f = Σ_s G_sᵀ diag(k_s, η_s k_s, b_s) G_s on the design coordinates
        (n_D, n_D); P_k, P_h, P_b = Σ_s R_sᵀ diag(k_s, η_s k_s, b_s) G_s (3, n_D), the map
        from δ_D to the free mounts' total force; R_s = R_s(t_s) and G_s = G_s(p, t_s) when
        the model is tilted.
        """
        if self._terms is not None:
            return self._terms
        eta = ca.DM(self._eta_free.ravel())
        sums = []
        for values in (self.k, self.k * eta, self.b):
            total = ca.SX.zeros(3, len(self.design_coordinates))
            for j, g in enumerate(self._g_free):
                axes_t = self._free_axes(j).T
                total += ca.mtimes([axes_t, ca.diag(values[3 * j : 3 * j + 3]), g])
            sums.append(total)
        self._terms = ca.Function(
            "design_terms",
            [self.p, self.k, self.b, *self._angle_inputs],
            [self._kf, self._hf, self._bf, *sums],
            ["p", "k", "b", *self._angle_names],
            ["K", "H", "B", "Pk", "Ph", "Pb"],
        )
        return self._terms

    def _force_point(self, order: tuple[int, ...], method: str, gram: bool = False) -> ca.Function:
        """SX function (K_f, H_f, B_f, P_k, P_h, P_b, data) -> squared ratio at one frequency
        (with ``gram``: the column (p·p, q·q, p·q) of the total force F = p + iq)."""
        key = (order, method, gram)
        if key in self._points:
            return self._points[key]
        n_d = len(self.design_coordinates)
        square = ca.SX.sym("K", n_d, n_d), ca.SX.sym("H", n_d, n_d), ca.SX.sym("B", n_d, n_d)
        maps = ca.SX.sym("Pk", 3, n_d), ca.SX.sym("Ph", 3, n_d), ca.SX.sym("Pb", 3, n_d)
        kf, hf, bf = square
        pk, ph, pb = maps
        sizes = [1, n_d * n_d, n_d * n_d, n_d, n_d, 3 * n_d, 3 * n_d, 3, 3]
        data = ca.SX.sym("data", sum(sizes))
        parts, offset = [], 0
        for size in sizes:
            parts.append(data[offset : offset + size])
            offset += size
        w, c_re, c_im, q_re, q_im, fa_re, fa_im, fb_re, fb_im = parts
        s_re = ca.reshape(c_re, n_d, n_d) + kf
        s_im = ca.reshape(c_im, n_d, n_d) + hf + w * bf
        scale = np.tile(self._scale, 2) if method == "qr" else self._scale
        if method == "qr":
            real_form = ca.vertcat(ca.horzcat(s_re, -s_im), ca.horzcat(s_im, s_re))
            x = solve_scaled(real_form, ca.vertcat(q_re, q_im), scale)
            x_re, x_im = x[:n_d], x[n_d:]
        else:
            x_re, x_im = complex_symmetric_solve(s_re, s_im, q_re, q_im, scale, order)
        t_re = ca.reshape(fa_re, 3, n_d) + pk
        t_im = ca.reshape(fa_im, 3, n_d) + ph + w * pb
        f_re = ca.mtimes(t_re, x_re) - ca.mtimes(t_im, x_im) + fb_re
        f_im = ca.mtimes(t_re, x_im) + ca.mtimes(t_im, x_re) + fb_im
        if gram:
            out = ca.vertcat(ca.sumsqr(f_re), ca.sumsqr(f_im), ca.dot(f_re, f_im))
        else:
            out = ca.sumsqr(f_re) + ca.sumsqr(f_im)
        point = ca.Function("floor_force_point", [*square, *maps, data], [out])
        self._points[key] = point
        return point
