"""Batched evaluation of many type assignments at fixed mount positions (pure numpy).

Stiffness is linear in each mount's per-axis values, so per-mount basis matrices G_saᵀ G_sa
combine by tensor contraction for a whole chunk of designs at once; M is factorised once and
every stiffness is whitened by it, so the natural frequencies of a chunk come from one batched
``eigvalsh``. Static loads come from one batched solve (or a batched secant iteration where a
type has a force–deflection curve, converging to the kernel's Newton solution). The floor-force
objective (DESIGN §5) is a batched direct solve on the running speeds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..analysis.build import build_study
from ..dynamics import assemble
from ..dynamics.nonlinear import ForceDeflectionCurve
from ..dynamics.support import free_motions_of, solve_on_complement
from .space import DesignSpace

__all__ = ["SPEED_POINTS", "Evaluation", "LayoutEvaluator"]

SPEED_POINTS = 101  # DESIGN §5: the objective's grid over speed_range


@dataclass(frozen=True)
class Evaluation:
    """Screen of a chunk of D designs.

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        Natural frequencies, ascending, (D, n) [Hz].
    load : numpy.ndarray
        Static load along each mount's load axis, compression positive, (D, m) [N].
    compression : numpy.ndarray
        Static compression of each mount, (D, m) [m].
    tilt_rad : numpy.ndarray
        Largest static rotation about a horizontal axis of a body on mounts, (D,) [rad].
    isolation_ok : numpy.ndarray
        No natural frequency inside the forbidden window, (D,).
    load_ok, deflection_ok, tilt_ok : numpy.ndarray
        The static constraints, (D,).
    isolation_ratio : numpy.ndarray
        speed_range[0] / highest natural frequency below it (nan if none), (D,) [-].
    decoupling : numpy.ndarray
        Smallest dominant kinetic-energy share of the suspension modes (nan unless asked for
        by ``min_decoupling`` or the ``decoupling`` objective), (D,) [-].
    decoupling_ok : numpy.ndarray
        ``min_decoupling`` met, (D,).
    """

    frequency_hz: np.ndarray
    load: np.ndarray
    compression: np.ndarray
    tilt_rad: np.ndarray
    isolation_ok: np.ndarray
    load_ok: np.ndarray
    deflection_ok: np.ndarray
    tilt_ok: np.ndarray
    isolation_ratio: np.ndarray
    decoupling: np.ndarray | None = None
    decoupling_ok: np.ndarray | None = None

    @property
    def feasible(self) -> np.ndarray:
        """All constraints met, (D,)."""
        ok = self.isolation_ok & self.load_ok & self.deflection_ok & self.tilt_ok
        return ok if self.decoupling_ok is None else ok & self.decoupling_ok


class LayoutEvaluator:
    """Evaluate type assignments of a design space with the mounts at given positions.

    Parameters
    ----------
    space : DesignSpace
        The design space.
    positions : dict, optional
        Mount name → position [m]; default: the positions as written.
    """

    def __init__(self, space: DesignSpace, positions: dict[str, np.ndarray] | None = None):
        self.space = space
        problem = space.problem
        study = build_study(problem, positions=positions)
        self.study = study
        model = study.model
        self.model = model
        n = model.n_dofs
        mount_elements = [s for s, e in enumerate(model.elements) if e.is_mount]
        self.mount_elements = mount_elements
        jac = model.element_jacobians  # (E, 6, n)
        # Constant part: joints (and anything that is not a mount).
        fixed = [s for s in range(len(model.elements)) if s not in mount_elements]
        joints_only = type(model)(
            model.bodies,
            tuple(model.elements[s] for s in fixed),
            model.dofs,
            model.vertical,
            model.gravity,
        )
        base = assemble(joints_only)
        self.mass = base.mass
        factor = np.linalg.cholesky(self.mass)
        self._whiten = scipy.linalg.solve_triangular(factor, np.eye(n), lower=True)  # L⁻¹
        g = jac[mount_elements]  # (m, 6, n)
        self._g = g
        basis = np.einsum("sai,saj->saij", g, g)  # (m, 6, n, n)
        self._basis_hat = self._whiten @ basis @ self._whiten.T
        self._c0 = base.stiffness
        self._b0 = base.damping
        self._basis = basis
        self._c0_hat = self._whiten @ base.stiffness @ self._whiten.T
        self._axes = np.array([model.elements[s].axes for s in mount_elements])  # (m, 3, 3)
        # Total floor force per unit local value: Σ_s R_sᵀ diag(k_s) G_s → basis (m, 3, 3, n).
        self._force_basis = np.einsum("sab,sai->sabi", self._axes, g[:, :3])
        self._gravity = model.gravity_load()
        self._vertical = model.vertical
        self._tables(space)
        self._element_k6 = np.array([e.stiffness6 for e in model.elements]).reshape(-1, 6)
        self._free_cache: dict[bytes, np.ndarray] = {}
        self._excitations = [
            (model.point_load(e.body, e.point, e.force), e.amplitude) for e in study.excitations
        ]
        carrying = sorted({model.elements[s].first_body for s in mount_elements})
        kept = list(model.kept)
        self._tilt_rows = [
            [
                kept.index(6 * b + 3 + a)
                for a in range(3)
                if a != model.vertical and 6 * b + 3 + a in kept
            ]
            for b in carrying
        ]

    def _tables(self, space: DesignSpace) -> None:
        """Per mount and candidate: stiffness, damping, loss, curve, load range."""
        m = len(space.mounts)
        width = max(len(c.candidates) for c in space.mounts)
        self._k = np.zeros((m, width, 6))
        self._b = np.zeros((m, width, 6))
        self._eta = np.zeros((m, width, 3))
        self._ratio = np.ones((m, width))
        self._range = np.tile([-np.inf, np.inf], (m, width, 1))
        self._curves: dict[tuple[int, int], ForceDeflectionCurve] = {}
        for s, choice in enumerate(space.mounts):
            for t, kind in enumerate(choice.candidates):
                self._k[s, t, :3] = kind.stiffness
                self._k[s, t, 3:] = kind.rotational_stiffness
                self._b[s, t, :3] = kind.damping
                self._b[s, t, 3:] = kind.rotational_damping
                self._eta[s, t] = kind.loss_factor
                if kind.load_range is not None:
                    self._range[s, t] = kind.load_range
                if kind.force_deflection is not None:
                    pts = np.asarray(kind.force_deflection, dtype=float)
                    self._curves[(s, t)] = ForceDeflectionCurve(pts[:, 0], pts[:, 1])
                    self._ratio[s, t] = float(kind.dynamic_ratio or 1.0)

    # -- assembly ---------------------------------------------------------------------------
    def _stiffness(self, k: np.ndarray, whitened: bool) -> np.ndarray:
        """C of a chunk from per-mount local values k (D, m, 6)."""
        basis = self._basis_hat if whitened else self._basis
        c0 = self._c0_hat if whitened else self._c0
        m, six, n, _ = basis.shape
        flat = k.reshape(len(k), m * six) @ basis.reshape(m * six, n * n)
        return c0 + flat.reshape(len(k), n, n)

    def operating_stiffness(
        self, choice: np.ndarray, scale: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dynamic stiffness, static load and compression of each mount for a chunk.

        Parameters
        ----------
        choice : numpy.ndarray
            Per-mount candidate indices, (D, m).
        scale : numpy.ndarray, optional
            Per design and mount, a factor on the type's stiffness and curve forces (rubber
            tolerance), (D, m) or (m,); default 1.

        Returns
        -------
        tuple of numpy.ndarray
            k (D, m, 6) [N/m, N m/rad], load (D, m) [N], compression (D, m) [m]; also sets
            the static coordinates of the chunk on ``self.last_static`` (D, n).
        """
        rows = np.arange(choice.shape[1])
        factor_all = (
            np.ones(choice.shape)
            if scale is None
            else np.broadcast_to(np.asarray(scale, dtype=float), choice.shape)
        )
        k_nominal = self._k[rows, choice] * factor_all[..., None]  # (D, m, 6)
        has_curve = np.zeros(choice.shape, dtype=bool)
        for s, t in self._curves:
            has_curve[:, s] |= choice[:, s] == t
        k_static = k_nominal.copy()
        for _ in range(60 if has_curve.any() else 1):
            c = self._stiffness(k_static, whitened=False)
            delta = self._static_coordinates(c, k_static)
            strain = np.einsum("sai,di->dsa", self._g[:, :3], delta)  # (D, m, 3)
            compression = -strain[..., 1]
            if not has_curve.any():
                break
            updated = k_static.copy()
            for (s, t), curve in self._curves.items():
                sel = choice[:, s] == t
                if not sel.any():
                    continue
                d = compression[sel, s]
                f = factor_all[sel, s]
                tangent = f * curve.tangent(d)
                secant = np.where(
                    d > 1e-12, f * curve.force(d) / np.where(d > 1e-12, d, 1.0), tangent
                )
                scale = tangent / self._k[s, t, 1]
                updated[sel, s, :3] = self._k[s, t, :3] * scale[:, None]
                updated[sel, s, 1] = secant
            change = np.max(np.abs(updated - k_static) / np.maximum(np.abs(k_static), 1e-300))
            k_static = updated
            if change < 1e-13:
                break
        load = k_static[..., 1] * compression
        k_dynamic = k_nominal.copy()
        for (s, t), curve in self._curves.items():
            sel = choice[:, s] == t
            if sel.any():
                factor = (
                    factor_all[sel, s]
                    * curve.tangent(compression[sel, s])
                    * self._ratio[s, t]
                    / self._k[s, t, 1]
                )
                k_dynamic[sel, s, :3] = self._k[s, t, :3] * factor[:, None]
        self.last_static = delta
        return k_dynamic, load, compression

    def _free_motions(self, k_mounts: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """Per design the index of its free-motion basis, and the bases (support.py)."""
        full = np.broadcast_to(self._element_k6, (len(k_mounts), *self._element_k6.shape)).copy()
        full[:, self.mount_elements] = k_mounts
        nonzero = (full != 0.0).reshape(len(full), -1)
        patterns, index = np.unique(nonzero, axis=0, return_inverse=True)
        bases = []
        for p in patterns:
            key = p.tobytes()
            if key not in self._free_cache:
                k6 = p.reshape(-1, 6).astype(float)
                self._free_cache[key] = free_motions_of(self.model, k6).vectors
            bases.append(self._free_cache[key])
        return index.reshape(-1), bases

    def _static_coordinates(self, c: np.ndarray, k_mounts: np.ndarray) -> np.ndarray:
        """δ_st = C⁻¹ F_g per design (D, n); nan for a design whose mounts leave a free motion
        that gravity moves (it cannot carry the machine). Sets ``last_free_count`` (D,)."""
        index, bases = self._free_motions(k_mounts)
        delta = np.full((len(c), len(self._gravity)), np.nan)
        count = np.zeros(len(c), dtype=int)
        for p, basis in enumerate(bases):
            sel = index == p
            count[sel] = basis.shape[1]
            work = np.abs(basis.T @ self._gravity)
            if np.any(work > 1e-9 * np.linalg.norm(self._gravity)):
                continue  # gravity moves a free motion: no static state
            delta[sel] = solve_on_complement(c[sel], self._gravity, basis)
        self.last_free_count = count
        return delta

    # -- screen -----------------------------------------------------------------------------
    def screen(self, group_choice: np.ndarray, scale: np.ndarray | None = None) -> Evaluation:
        """Frequencies, static state and constraint flags of a chunk of assignments.

        Parameters
        ----------
        group_choice : numpy.ndarray
            Per-group candidate indices, (D, n_groups).
        scale : numpy.ndarray, optional
            Stiffness factor per design and mount (see :meth:`operating_stiffness`).
        """
        design = self.space.problem.design
        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        k, load, compression = self.operating_stiffness(choice, scale)
        c_hat = self._stiffness(k, whitened=True)
        decoupling = np.full(len(choice), np.nan)
        if design.min_decoupling is not None or design.objective == "decoupling":
            omega2, vectors = np.linalg.eigh(c_hat)
            decoupling = self._worst_decoupling(vectors)
        else:
            omega2 = np.linalg.eigvalsh(c_hat)
        freq = np.sqrt(np.clip(omega2, 0.0, None)) / (2 * np.pi)
        # Free motions (found from the structure) are exactly 0 Hz: the lowest k of each design.
        freq[np.arange(freq.shape[1])[None, :] < self.last_free_count[:, None]] = 0.0
        rows = np.arange(choice.shape[1])
        limits = self._range[rows, choice]  # (D, m, 2)
        load_ok = np.all((load >= limits[..., 0]) & (load <= limits[..., 1]), axis=1)
        deflection_ok = np.ones(len(choice), dtype=bool)
        if design.max_static_deflection is not None:
            deflection_ok = np.all(compression <= design.max_static_deflection, axis=1)
        tilt = np.zeros(len(choice))
        for rows_b in self._tilt_rows:
            if rows_b:
                tilt = np.maximum(tilt, np.linalg.norm(self.last_static[:, rows_b], axis=1))
        tilt_ok = np.ones(len(choice), dtype=bool)
        if design.max_tilt is not None:
            tilt_ok = tilt <= design.max_tilt
        speed = self.study.speed_range_hz
        required = self.study.isolation_ratio
        if speed is None:
            iso_ok = np.ones(len(choice), dtype=bool)
            ratio = np.full(len(choice), np.nan)
        else:
            lo, hi = speed[0] / required, speed[1] * required
            iso_ok = ~np.any((freq >= lo) & (freq <= hi), axis=1)
            below = np.where((freq > 0) & (freq < speed[0]), freq, -np.inf).max(axis=1)
            ratio = np.where(np.isfinite(below), speed[0] / np.where(below > 0, below, 1), np.nan)
        decoupling_ok = np.ones(len(choice), dtype=bool)
        if design.min_decoupling is not None:
            decoupling_ok = decoupling >= design.min_decoupling
        return Evaluation(
            freq,
            load,
            compression,
            tilt,
            iso_ok,
            load_ok,
            deflection_ok,
            tilt_ok,
            ratio,
            decoupling,
            decoupling_ok,
        )

    def _worst_decoupling(self, vectors: np.ndarray) -> np.ndarray:
        """Smallest dominant kinetic-energy share over the suspension modes, per design.

        With Ĉ = L⁻¹CL⁻ᵀ and Ĉv = ω²v, the mode is φ = L⁻ᵀv and Mφ = Lv, so the share of
        coordinate j is (L⁻ᵀv)_j (Lv)_j (vᵀv = 1), summed per coordinate name over bodies.
        """
        shape = self._whiten.T @ vectors  # L⁻ᵀ v, (D, n, n)
        momentum = np.linalg.inv(self._whiten) @ vectors  # L v
        shares = shape * momentum  # (D, n coordinates, n modes)
        names = [label.rsplit(".", 1)[1] for label in self.model.coordinate_labels]
        groups = {}
        for j, name in enumerate(names):
            groups.setdefault(name, []).append(j)
        by_name = np.stack([shares[:, idx].sum(axis=1) for idx in groups.values()], axis=1)
        carrying = {e.first_body for e in self.model.elements if e.is_mount}
        n_susp = min(len(carrying) * len(self.model.dofs), shares.shape[-1])
        return by_name[:, :, :n_susp].max(axis=1).min(axis=1)

    # -- objective --------------------------------------------------------------------------
    def _dynamic_stiffness(self, part: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, ...]:
        """Per-mount k, b, η and Z(Ω) = C + iH − Ω²M + iΩB for a chunk of designs.

        Returns
        -------
        tuple of numpy.ndarray
            k (D, m, 6), b (D, m, 6), η (D, m, 3) and Z (D, F, n, n), complex.
        """
        rows = np.arange(part.shape[1])
        k, _, _ = self.operating_stiffness(part)
        b = self._b[rows, part]
        eta = self._eta[rows, part]
        m, six, n, _ = self._basis.shape
        basis = self._basis.reshape(m * six, n * n)
        damping = self._b0 + (b.reshape(len(part), m * six) @ basis).reshape(len(part), n, n)
        hyst = np.zeros_like(k)
        hyst[..., :3] = eta * k[..., :3]
        hysteretic = (hyst.reshape(len(part), m * six) @ basis).reshape(len(part), n, n)
        w = omega[None, :, None, None]
        stiffness = self._stiffness(k, whitened=False)
        z = (stiffness + 1j * hysteretic)[:, None] - w**2 * self.mass + 1j * w * damping[:, None]
        return k, b, eta, z

    def transmissibility(self, group_choice: np.ndarray, chunk: int = 16) -> np.ndarray:
        """DESIGN §5 objective: max over excitations and 101 speeds of |Σ_s f_s| / amplitude."""
        return self.responses(group_choice, chunk)[0]

    def responses(self, group_choice: np.ndarray, chunk: int = 16) -> tuple[np.ndarray, np.ndarray]:
        """Floor-force ratio T and displacement of the design point over the running speeds.

        T = max over excitations and 101 speeds of |Σ_s f_s| / amplitude (DESIGN §5); the
        displacement is max over excitations and speeds of |u(point)|, the Euclidean norm of
        the complex displacement vector of ``design.point`` (nan without a point).

        Parameters
        ----------
        group_choice : numpy.ndarray
            Per-group candidate indices, (D, n_groups).
        chunk : int
            Designs per batched solve (memory: chunk × 101 × n² complex).

        Returns
        -------
        tuple of numpy.ndarray
            T [-] and displacement [m] per design, each (D,); nan without speed range or
            excitations.
        """
        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        speed = self.study.speed_range_hz
        out = np.full(len(choice), np.nan)
        disp = np.full(len(choice), np.nan)
        if speed is None or not self._excitations:
            return out, disp
        point_jac = None
        design = self.space.problem.design
        if design.point is not None:
            body = [b.name for b in self.model.bodies].index(design.point_body)
            point_jac = self.model.point_jacobian(body, np.asarray(design.point, float))
        omega = 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
        for start in range(0, len(choice), chunk):
            part = choice[start : start + chunk]
            k, b, eta, z = self._dynamic_stiffness(part, omega)
            # Total floor force operator per design and speed: Σ_s R_sᵀ (k(1+iη) + iΩ b) G_s
            k_complex = k[..., :3] * (1 + 1j * eta)
            worst = np.zeros(len(part))
            worst_disp = np.zeros(len(part))
            for load, amplitude in self._excitations:
                delta = np.linalg.solve(z, np.broadcast_to(load, z.shape[:-1])[..., None])[..., 0]
                strain = np.einsum("sai,dfi->dfsa", self._g[:, :3], delta)  # (D, F, m, 3)
                local = (
                    k_complex[:, None] + 1j * omega[None, :, None, None] * b[:, None, :, :3]
                ) * strain
                total = np.einsum("dfsa,sab->dfb", local, self._axes)
                ratio = np.linalg.norm(total, axis=-1) / amplitude
                worst = np.maximum(worst, ratio.max(axis=1))
                if point_jac is not None:
                    u = np.linalg.norm(delta @ point_jac.T, axis=-1)
                    worst_disp = np.maximum(worst_disp, u.max(axis=1))
            out[start : start + chunk] = worst
            if point_jac is not None:
                disp[start : start + chunk] = worst_disp
        return out, disp

    # -- passive isolation ------------------------------------------------------------------
    def floor_grid(self, case) -> np.ndarray:
        """Frequencies [Hz] over which a floor excitation is judged: its spectrum's table, or
        the analysis band (without 0 Hz for velocity and acceleration amplitudes)."""
        if case.spectrum is not None:
            lo, hi = case.spectrum[0][0], case.spectrum[0][-1]
        else:
            lo, hi = self.study.frequency_hz[0], self.study.frequency_hz[-1]
        grid = np.linspace(lo, hi, SPEED_POINTS)
        return grid[grid > 0] if case.quantity != "displacement" else grid

    def floor_responses(
        self, group_choice: np.ndarray, chunk: int = 16
    ) -> tuple[np.ndarray, np.ndarray]:
        """Motion of the design point under the floor excitations (passive isolation).

        Returns
        -------
        tuple of numpy.ndarray
            Per design (D,): the largest motion transmissibility |u(point)| / |u_f| [-] and
            the largest displacement amplitude |u(point)| [m] (the floor's amplitude times the
            transmissibility) over the floor excitations and their grids; nan without floor
            excitations or a design point.
        """
        from ..dynamics import mount_phase_lags

        choice = self.space.mount_indices(np.atleast_2d(group_choice))
        ratio = np.full(len(choice), np.nan)
        motion = np.full(len(choice), np.nan)
        design = self.space.problem.design
        cases = self.study.floor_excitations
        if not cases or design.point is None:
            return ratio, motion
        body = [b.name for b in self.model.bodies].index(design.point_body)
        point_jac = self.model.point_jacobian(body, np.asarray(design.point, float))
        ratio[:] = 0.0
        motion[:] = 0.0
        for case in cases:
            freq = self.floor_grid(case)
            omega = 2 * np.pi * freq
            floor = case.displacement(freq)
            delays = mount_phase_lags(self.model, case.wave_direction, case.wave_speed)
            local = np.einsum("sab,b->sa", self._axes, case.direction)  # R_s d, (m, 3)
            # v_sa = G_sa (R_s d)_a: generalised load per unit z_sa, (m, 3, n)
            vectors = self._g[:, :3] * local[:, :, None]
            phase = np.exp(-1j * omega[:, None] * delays[None, :])  # (F, m)
            for start in range(0, len(choice), chunk):
                part = choice[start : start + chunk]
                k, b, eta, z = self._dynamic_stiffness(part, omega)
                zs = (
                    k[:, None, :, :3] * (1 + 1j * eta[:, None])
                    + 1j * omega[None, :, None, None] * b[:, None, :, :3]
                )  # (D, F, m, 3)
                load = np.einsum("dfsa,san,fs->dfn", zs, vectors, phase)
                delta = np.linalg.solve(z, load[..., None])[..., 0]
                u = np.linalg.norm(delta @ point_jac.T, axis=-1)  # (D, F) per unit floor motion
                ratio[start : start + chunk] = np.maximum(
                    ratio[start : start + chunk], u.max(axis=1)
                )
                absolute = np.where(np.isfinite(floor), u * np.nan_to_num(floor), 0.0)
                motion[start : start + chunk] = np.maximum(
                    motion[start : start + chunk], absolute.max(axis=1)
                )
        return ratio, motion

    # -- tolerance ---------------------------------------------------------------------------
    def robust_screen(
        self, group_choice: np.ndarray, tolerance: float, max_vertices: int = 64, seed: int = 0
    ) -> tuple[Evaluation, int]:
        """Screen requiring the constraints for every stiffness within ±tolerance per mount.

        Isolation is checked exactly for linear mounts: each natural frequency is monotone in
        every mount's stiffness (Loewner order), so over the box of factors [1 − tol, 1 + tol]
        it sweeps exactly the interval between its values at all-(1 − tol) and all-(1 + tol),
        and the window must miss every such interval. The static constraints (the load split
        depends on stiffness ratios) are checked on a scenario set: every vertex of the box when
        there are at most ``max_vertices`` (else that many seeded random vertices) plus the two
        uniform corners; for nonlinear mounts isolation uses the same scenarios.

        Returns
        -------
        tuple
            The evaluation (nominal values, robust flags) and the number of scenarios.
        """
        nominal = self.screen(group_choice)
        gc = np.atleast_2d(group_choice)
        m = len(self.space.mounts)
        if 2**m <= max_vertices:
            vertices = np.array(list(np.ndindex(*(2,) * m)), dtype=float)
        else:
            rng = np.random.default_rng(seed)
            vertices = rng.integers(0, 2, size=(max_vertices, m)).astype(float)
        vertices = np.vstack([vertices, np.zeros(m), np.ones(m)])
        factors = 1.0 - tolerance + 2.0 * tolerance * vertices
        # Only designs feasible at nominal stiffness can be robustly feasible.
        alive = nominal.feasible.copy()
        rows = np.flatnonzero(alive)
        iso_ok = np.zeros(len(gc), dtype=bool)
        load_ok, deflection_ok, tilt_ok = iso_ok.copy(), iso_ok.copy(), iso_ok.copy()
        decoupling_ok = iso_ok.copy()
        if rows.size:
            sub = gc[rows]
            ok = {
                key: np.ones(len(rows), dtype=bool)
                for key in ("iso", "load", "defl", "tilt", "dec")
            }
            for factor in factors:
                e = self.screen(sub, np.broadcast_to(factor, (len(sub), m)))
                ok["load"] &= e.load_ok
                ok["defl"] &= e.deflection_ok
                ok["tilt"] &= e.tilt_ok
                if e.decoupling_ok is not None:
                    ok["dec"] &= e.decoupling_ok
                if self._curves:
                    ok["iso"] &= e.isolation_ok
            speed = self.study.speed_range_hz
            if not self._curves and speed is not None:
                soft = self.screen(sub, np.full((len(sub), m), 1.0 - tolerance)).frequency_hz
                stiff = self.screen(sub, np.full((len(sub), m), 1.0 + tolerance)).frequency_hz
                lo = speed[0] / self.study.isolation_ratio
                hi = speed[1] * self.study.isolation_ratio
                ok["iso"] = ~np.any((stiff >= lo) & (soft <= hi), axis=1)
            iso_ok[rows], load_ok[rows], deflection_ok[rows] = ok["iso"], ok["load"], ok["defl"]
            tilt_ok[rows], decoupling_ok[rows] = ok["tilt"], ok["dec"]
        # Designs infeasible at nominal keep their nominal flags (they fail anyway).
        iso_ok[~alive] = nominal.isolation_ok[~alive]
        load_ok[~alive] = nominal.load_ok[~alive]
        deflection_ok[~alive] = nominal.deflection_ok[~alive]
        tilt_ok[~alive] = nominal.tilt_ok[~alive]
        if nominal.decoupling_ok is not None:
            decoupling_ok[~alive] = nominal.decoupling_ok[~alive]
        evaluation = Evaluation(
            nominal.frequency_hz,
            nominal.load,
            nominal.compression,
            nominal.tilt_rad,
            iso_ok & nominal.isolation_ok,
            load_ok & nominal.load_ok,
            deflection_ok & nominal.deflection_ok,
            tilt_ok & nominal.tilt_ok,
            nominal.isolation_ratio,
            nominal.decoupling,
            None if nominal.decoupling_ok is None else decoupling_ok & nominal.decoupling_ok,
        )
        return evaluation, len(factors)

    def feasible_share(
        self, group_choice: np.ndarray, tolerance: float, samples: int = 1000, seed: int = 0
    ) -> float:
        """Yield: the share of sampled mount sets (each stiffness uniform within ±tolerance,
        independently) for which one design stays feasible [-]."""
        rng = np.random.default_rng(seed)
        factors = rng.uniform(
            1.0 - tolerance, 1.0 + tolerance, size=(samples, len(self.space.mounts))
        )
        choice = np.repeat(np.atleast_2d(group_choice), samples, axis=0)
        return float(self.screen(choice, factors).feasible.mean())
