"""The IPOPT program over mount positions: the NLP built on :class:`SymbolicMounts`.

Part of the symbolic package (the only place CasADi is imported).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from .model import SymbolicMounts, psd_factor

__all__ = ["NlpOutcome", "PositionProgram"]


@dataclass(frozen=True)
class NlpOutcome:
    """What one IPOPT run returned.

    Attributes
    ----------
    x : numpy.ndarray
        Final variables (scaled positions, τ, entries of L).
    positions : numpy.ndarray
        Free mounts' positions at ``x``, shape (m, 3) [m].
    success : bool
        IPOPT reported convergence.
    status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    time_s : float
        Wall time of the solve [s].
    lam_g : numpy.ndarray
        Constraint multipliers (warm start of a re-solve).
    lam_x : numpy.ndarray
        Bound multipliers.
    """

    x: np.ndarray
    positions: np.ndarray
    success: bool
    status: str
    iterations: int
    time_s: float
    lam_g: np.ndarray
    lam_x: np.ndarray


class PositionProgram:
    """IPOPT over the free mounts' positions at fixed stiffness and damping.

    minimise τ over x = (z, τ, L) subject to

    - ratio²_e(Ω_j; p)/t₀² ≤ τ² for every excitation e and grid speed Ω_j
      (:meth:`SymbolicMounts.floor_force_map`; t = t₀ τ is the largest ratio on the grid);
    - A(p) = L Lᵀ on the lower triangle, L lower-triangular with diag ≥ 0, A the whitened
      slack of :meth:`SymbolicMounts.frequency_slack` — the formulation of "every
      suspension frequency ≤ ω_max" that stays reliable at repeated eigenvalues;
    - lo_s ≤ load_s(p) ≤ hi_s (scaled by max(|lo_s|, |hi_s|));
    - compression_s(p) ≤ max (every mount of the model, scaled by max);
    - static tilt² ≤ max_tilt² per body on mounts, and τ ≤ max_ratio / t₀ where given;
    - −1 ≤ z ≤ 1 (variable bounds), p = centre + half_width ∘ z for the coordinates with a
      positive half width; the others stay at ``centre``.

    The grid's numeric data (condensed dynamic stiffness and loads per speed) are constants of
    the NLP: a symbolic parameter would make CasADi differentiate through them, about 7×
    slower Hessians (measured); refining the grid builds a new program instead.

    Parameters
    ----------
    mounts : SymbolicMounts
        The symbolic model.
    centre, half_width : numpy.ndarray
        Region centre and half width per free mount, shape (m, 3) [m].
    stiffness, damping : numpy.ndarray
        Local stiffness [N/m] and damping [N s/m] of the free mounts, shape (m, 3).
    loads : sequence of (numpy.ndarray, float)
        Generalised excitation loads Q (n,) [N, N m] and their amplitudes [N].
    omega_grid : numpy.ndarray
        Speeds of the force constraints [rad/s].
    omega_max : float
        Highest allowed suspension frequency [rad/s].
    objective_scale : float
        t₀ [-], a typical floor-force ratio (keeps τ of order one).
    load_ranges : numpy.ndarray, optional
        Allowed static load per free mount, shape (m, 2) [N]; ±inf for no limit.
    max_static_deflection : float, optional
        Largest static compression of any mount [m].
    method : {"ldl", "qr"}
        Symbolic solve of the floor-force systems (:meth:`SymbolicMounts.floor_force_ratio`).
    pivot_speed : float, optional
        Angular frequency whose pivot order ``"ldl"`` uses for every slot [rad/s].
    max_tilt : float, optional
        Largest static tilt [rad]: for each list of ``tilt_rows`` (the horizontal rotation
        coordinates of one body on mounts), Σ δ_j² ≤ max_tilt² (scaled by max_tilt²).
    tilt_rows : sequence of sequence of int
        Kept-coordinate indices per body whose tilt is limited.
    max_ratio : float, optional
        Largest floor-force ratio on the grid (``max_transmissibility``): τ ≤ max_ratio / t₀.
    options : dict, optional
        Extra IPOPT options (without the ``ipopt.`` prefix).
    """

    def __init__(
        self,
        mounts: SymbolicMounts,
        centre: np.ndarray,
        half_width: np.ndarray,
        stiffness: np.ndarray,
        damping: np.ndarray,
        loads: Sequence[tuple[np.ndarray, float]],
        omega_grid: np.ndarray,
        omega_max: float,
        objective_scale: float = 1.0,
        load_ranges: np.ndarray | None = None,
        max_static_deflection: float | None = None,
        method: Literal["ldl", "qr"] = "ldl",
        pivot_speed: float | None = None,
        options: dict | None = None,
        casadi_options: dict | None = None,
        max_tilt: float | None = None,
        tilt_rows: Sequence[Sequence[int]] = (),
        max_ratio: float | None = None,
    ):
        m = mounts.n_free
        self._mounts = mounts
        self._loads = [(np.asarray(q, dtype=float), float(a)) for q, a in loads]
        centre = np.asarray(centre, dtype=float).reshape(m, 3)
        half_width = np.asarray(half_width, dtype=float).reshape(m, 3)
        self._centre, self._half = centre, half_width
        self._moving = np.flatnonzero(half_width.ravel() > 0.0)
        self.grid = np.atleast_1d(np.asarray(omega_grid, dtype=float))
        n_z = len(self._moving)
        z = ca.MX.sym("z", n_z)
        spread = ca.DM(
            ca.Sparsity.triplet(3 * m, n_z, [int(i) for i in self._moving], list(range(n_z))),
            half_width.ravel()[self._moving],
        )
        p = ca.DM(centre.ravel()) + ca.mtimes(spread, z)
        tau = ca.MX.sym("tau")
        k = ca.DM(np.asarray(stiffness, dtype=float).ravel())
        b = ca.DM(np.asarray(damping, dtype=float).ravel())
        self._t0 = float(objective_scale)

        order = None
        if method == "ldl" and pivot_speed is not None:
            q0, a0 = self._loads[0]
            order = mounts.pivot_order(mounts.floor_force_data(q0, a0, [pivot_speed])[:, 0])
        data = np.hstack([mounts.floor_force_data(q, a, self.grid) for q, a in self._loads])
        count = data.shape[1]
        ratio_sq = mounts.floor_force_map(count, method, order)(p, k, b, ca.DM(data))
        g_parts = [ratio_sq / self._t0**2 - tau**2]
        lbg, ubg = [np.full(count, -np.inf)], [np.zeros(count)]

        slack = mounts.frequency_slack(omega_max)(p, k)
        n_a = slack.shape[0]
        rows, cols = np.tril_indices(n_a)
        n_l = len(rows)
        lvec = ca.MX.sym("L", n_l)
        flat = [int(i + j * n_a) for i, j in zip(rows, cols, strict=True)]
        placement = ca.DM(ca.Sparsity.triplet(n_a * n_a, n_l, flat, list(range(n_l))), 1.0)
        lower = ca.reshape(ca.mtimes(placement, lvec), n_a, n_a)
        product = ca.mtimes(lower, lower.T)
        g_parts.append(ca.vec(slack)[flat] - ca.vec(product)[flat])
        lbg.append(np.zeros(n_l))
        ubg.append(np.zeros(n_l))
        self._tril = (rows, cols)

        if load_ranges is not None:
            ranges = np.asarray(load_ranges, dtype=float).reshape(m, 2)
            finite = np.where(np.isfinite(ranges), np.abs(ranges), 0.0)
            scale = np.maximum(finite.max(axis=1), 1.0)
            g_parts.append(mounts.static(p, k)[1] / ca.DM(scale))
            lbg.append(ranges[:, 0] / scale)
            ubg.append(ranges[:, 1] / scale)
        if max_static_deflection is not None:
            compression = mounts.compression(p, k)
            g_parts.append(compression / float(max_static_deflection))
            lbg.append(np.full(compression.shape[0], -np.inf))
            ubg.append(np.ones(compression.shape[0]))

        if max_tilt is not None and any(len(r) for r in tilt_rows):
            delta = mounts.static(p, k)[0]
            for rows_b in (r for r in tilt_rows if len(r)):
                tilt_sq = sum(delta[int(j)] ** 2 for j in rows_b)
                g_parts.append(tilt_sq / float(max_tilt) ** 2)
                lbg.append(np.array([-np.inf]))
                ubg.append(np.array([1.0]))

        self.n_z, self.n_l, self.n_a = n_z, n_l, n_a
        self._lbx = np.concatenate([-np.ones(n_z), [0.0], np.where(rows == cols, 0.0, -np.inf)])
        tau_max = np.inf if max_ratio is None else float(max_ratio) / self._t0
        self._ubx = np.concatenate([np.ones(n_z), [tau_max], np.full(n_l, np.inf)])
        self._lbg, self._ubg = np.concatenate(lbg), np.concatenate(ubg)
        self._slack = ca.Function("slack_z", [z], [slack])
        self._ratio = ca.Function("ratio_z", [z], [ratio_sq])
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 500,
            "ipopt.tol": 1e-9,
        }
        for key, value in (options or {}).items():
            opts[f"ipopt.{key}"] = value
        opts.update(casadi_options or {})
        nlp = {
            "x": ca.vertcat(z, tau, lvec),
            "f": tau,
            "g": ca.vertcat(*g_parts),
        }
        self._solver = ca.nlpsol("positions", "ipopt", nlp, opts)

    def scaled(self, positions: np.ndarray) -> np.ndarray:
        """Scaled position variables z of positions (m, 3) [m] (clipped to [−1, 1])."""
        flat = np.asarray(positions, dtype=float).ravel()
        index = self._moving
        z = (flat[index] - self._centre.ravel()[index]) / self._half.ravel()[index]
        return np.clip(z, -1.0, 1.0)

    def positions(self, z: np.ndarray) -> np.ndarray:
        """Positions (m, 3) [m] of scaled variables z."""
        flat = self._centre.ravel().copy()
        flat[self._moving] += self._half.ravel()[self._moving] * np.asarray(z, dtype=float)
        return flat.reshape(self._centre.shape)

    def grid_ratio(self, z: np.ndarray) -> float:
        """Largest floor-force ratio on the current grid at z (symbolic model) [-]."""
        return float(np.sqrt(np.max(np.array(self._ratio(z)))))

    def initial_point(self, positions: np.ndarray, tau: float | None = None) -> np.ndarray:
        """Variables at given positions: L from A projected onto the PSD cone.

        τ defaults to the largest grid ratio there / t₀ (a feasible value).
        """
        z = self.scaled(positions)
        if tau is None:
            tau = self.grid_ratio(z) / self._t0
        lower = psd_factor(np.array(self._slack(z)))
        rows, cols = self._tril
        return np.concatenate([z, [tau], lower[rows, cols]])

    def solve(self, x0: np.ndarray) -> NlpOutcome:
        """Run IPOPT from x0 on the current grid."""
        args = {
            "x0": x0,
            "lbx": self._lbx,
            "ubx": self._ubx,
            "lbg": self._lbg,
            "ubg": self._ubg,
        }
        start = time.perf_counter()
        result = self._solver(**args)
        elapsed = time.perf_counter() - start
        stats = self._solver.stats()
        x = np.array(result["x"]).ravel()
        return NlpOutcome(
            x=x,
            positions=self.positions(x[: self.n_z]),
            success=bool(stats.get("success", False)),
            status=str(stats.get("return_status", "unknown")),
            iterations=int(stats.get("iter_count", 0)),
            time_s=elapsed,
            lam_g=np.array(result["lam_g"]).ravel(),
            lam_x=np.array(result["lam_x"]).ravel(),
        )
