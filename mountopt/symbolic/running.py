"""IPOPT over mount positions and tilt angles together: the one program of the continuous step.

The types are fixed (stiffness, damping and loss factors of the model). Two callers build it:

- :func:`mountopt.optimize.joint.optimise_jointly`, under the running cases (a rotating
  unbalance, a torque, amplitudes over speed, several orders and operating ranges), with the
  tilt angles free or not, on every case's 101 speeds;
- :func:`mountopt.optimize.positions.optimise_positions`, the constant-force special case:
  positions only (no tilt group), ``"norm"`` columns of constant forces on a speed grid that
  it refines, ``max_transmissibility`` as a ``ratio_limit`` on those same columns.

Variables x = (z, u, τ, L):

- z ∈ [−1, 1]: the free mounts' moving position coordinates, p = centre + half ∘ z [m];
- u: one angle per tilt group [rad], relative to the model's angles, within the group's
  bounds; every member of a group turns by the same u about its own tilt axis (a mirror pair
  declares mirrored axes, so it tilts in mirror image);
- τ ≥ 0: the objective over its scale t₀;
- L: the lower-triangular factor of the frequency slack A(p, t) = L Lᵀ (OPTIMISATION-NOTES:
  the formulation of "every suspension mode ≤ ω_max" that stays reliable at repeated
  eigenvalues).

The floor force of each running case at each of its speeds is one column of data
(:meth:`SymbolicMounts.floor_force_data`, complex unit loads times the amplitude where the
objective is absolute). The total force F = p + iq enters through its Gram entries:

- ``"norm"`` columns (the ratio T = |F| / A): |F|² = p·p + q·q ≤ (t₀τ)²;
- ``"peak"`` columns (the floor force, max_t |Re(F e^{iωt})| = √λ_max(G), G the 2×2 Gram
  matrix [[p·p, p·q], [p·q, q·q]]): λ_max(G) = (p·p + q·q)/2 + √(((p·p − q·q)/2)² + (p·q)²)
  ≤ (t₀τ)², with ε² = :data:`SMOOTHING`² (in units of t₀⁴) added under the root. The root is
  not differentiable where the force ellipse is a circle (a rotating unbalance comes close);
  smoothed, the constraint is an upper bound of λ_max too high by at most ε t₀², so every
  point it admits satisfies the exact constraint, and the optimum is at most ~ε/2 (relative)
  above the exact one. Two exact smooth forms were tried and dropped: trace and determinant
  of (t₀τ)² I − G ≥ 0 (the determinant's gradient vanishes at a circle: IPOPT stalled on
  the genset) and (t₀τ)² I − G = N Nᵀ with three auxiliary variables per column (IPOPT
  diverged from starts 3° from the optimum); the smoothed form converged from every start
  tried (31°, 43°, 49° → 46.18°, 26–56 iterations).

Every derivative is CasADi's exact one. The problem is not convex: an answer is a local
optimum; its caller re-checks it with the numpy kernel.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import casadi as ca
import numpy as np

from .factor import slack_factor
from .model import SymbolicMounts

__all__ = ["SMOOTHING", "ForceColumns", "RunningOutcome", "RunningProgram"]

#: ε of the smoothed peak-force constraint, in units of t₀² (module notes) [-].
SMOOTHING = 1e-8


@dataclass(frozen=True)
class ForceColumns:
    """Floor-force data columns of one constraint family.

    Attributes
    ----------
    data : numpy.ndarray
        Columns of :meth:`SymbolicMounts.floor_force_data`, (n_data, count).
    kind : {"norm", "peak"}
        |F| (the ratio T per unit amplitude) or the peak over a cycle (the floor force).
    """

    data: np.ndarray
    kind: Literal["norm", "peak"]


@dataclass(frozen=True)
class RunningOutcome:
    """One IPOPT run of :class:`RunningProgram`.

    Attributes
    ----------
    x : numpy.ndarray
        Final variables (z, u, τ, L).
    positions : numpy.ndarray
        Free mounts' positions, (m, 3) [m].
    angles : numpy.ndarray
        Per tilt group, the angle relative to the model's [rad].
    value : float
        The objective at the answer on the program's columns (symbolic model) [-] or [N].
    success : bool
        IPOPT reported convergence.
    status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    time_s : float
        Wall time [s].
    """

    x: np.ndarray
    positions: np.ndarray
    angles: np.ndarray
    value: float
    success: bool
    status: str
    iterations: int
    time_s: float


class RunningProgram:
    """minimise τ over positions and group angles (module notes).

    Parameters
    ----------
    mounts : SymbolicMounts
        The symbolic model; tilted (``tilt_axes`` given) when ``groups`` is not empty.
    centre, half_width : numpy.ndarray
        Region centre and half width per free mount, (m, 3) [m]; 0 half width keeps a
        coordinate fixed.
    groups : sequence of sequence of int
        Per tilt group, the indices (into the free mounts) of its members.
    angle_bounds : numpy.ndarray
        Per group (lo, hi) of its relative angle [rad], (n_g, 2).
    stiffness, damping : numpy.ndarray
        The free mounts' local stiffness [N/m] and damping [N s/m], (m, 3).
    objective : ForceColumns
        The columns whose largest value is minimised.
    objective_scale : float or None
        t₀, a typical objective value (τ = objective / t₀ is of order one); None: the
        objective at the model's design (``mounts.positions0``, zero relative angles).
    omega_max : float or None
        Highest allowed suspension frequency [rad/s] (None: no frequency limit).
    ratio_limit : tuple of (ForceColumns, float), optional
        ``norm`` columns and the largest ratio they may reach (``max_transmissibility``).
    load_ranges : numpy.ndarray, optional
        Per free mount (lo, hi) of its static load on its load axis [N], ±inf for none, (m, 2).
    max_static_deflection : float, optional
        Largest static compression of any mount [m].
    tilt_limit : tuple of (float, sequence of sequence of int), optional
        (max_tilt [rad], per body the kept-coordinate indices of its horizontal rotations).
    method : {"ldl", "qr"}
        Symbolic solve of the floor-force systems (see :meth:`SymbolicMounts.floor_force_ratio`).
    order : sequence of int, optional
        Pivot order of ``"ldl"``.
    options : dict, optional
        Extra IPOPT options (without the ``ipopt.`` prefix); they override the defaults
        (``tol`` 1e-10, ``max_iter`` 500).
    casadi_options : dict, optional
        Options of ``casadi.nlpsol`` itself, e.g. ``{"expand": True}``: an SX expansion
        costs time to build and solves faster, worth it when several starts reuse it.
    """

    def __init__(
        self,
        mounts: SymbolicMounts,
        centre: np.ndarray,
        half_width: np.ndarray,
        groups: Sequence[Sequence[int]],
        angle_bounds: np.ndarray,
        stiffness: np.ndarray,
        damping: np.ndarray,
        objective: ForceColumns,
        objective_scale: float | None,
        omega_max: float | None,
        ratio_limit: tuple[ForceColumns, float] | None = None,
        load_ranges: np.ndarray | None = None,
        max_static_deflection: float | None = None,
        tilt_limit: tuple[float, Sequence[Sequence[int]]] | None = None,
        method: Literal["ldl", "qr"] = "ldl",
        order: Sequence[int] | None = None,
        options: dict | None = None,
        casadi_options: dict | None = None,
    ):
        m = mounts.n_free
        if bool(groups) != mounts.tilted:
            raise ValueError("angle groups need a tilted SymbolicMounts, and only then")
        self._mounts, self._method, self._order = mounts, method, order
        self._centre = np.asarray(centre, dtype=float).reshape(m, 3)
        self._half = np.asarray(half_width, dtype=float).reshape(m, 3)
        self._moving = np.flatnonzero(self._half.ravel() > 0.0)
        self.n_z, self.n_u = len(self._moving), len(groups)
        z, u, tau = ca.MX.sym("z", self.n_z), ca.MX.sym("u", self.n_u), ca.MX.sym("tau")
        self._design = self._design_of(z, u, groups, stiffness, damping)
        self._objective_kind = objective.kind
        self._gram = self._gram_of(objective)
        self._value = ca.Function("gram", [z, u], [self._gram])
        if objective_scale is None:
            objective_scale = self.value(self.scaled(mounts.positions0), np.zeros(self.n_u))
        self._t0 = max(float(objective_scale), 1e-300)

        g, lbg, ubg = self._objective_rows(self._gram, objective.kind, tau)
        self._ratio_rows(objective, ratio_limit, g, lbg, ubg)
        lvec = self._frequency_rows(omega_max, z, u, g, lbg, ubg)
        self._static_rows(load_ranges, max_static_deflection, tilt_limit, g, lbg, ubg)
        self._bounds(np.asarray(angle_bounds, dtype=float).reshape(self.n_u, 2), lbg, ubg)
        x = ca.vertcat(z, u, tau, lvec)
        self._build_solver(x, tau, ca.vertcat(*g), options, casadi_options)

    def _design_of(self, z: ca.MX, u: ca.MX, groups, stiffness, damping) -> tuple:
        """(p, k, b, angles): positions p = centre + half ∘ z, each free mount's relative
        angle its group's u (``[]`` without groups), stiffness and damping as constants."""
        m = self._mounts.n_free
        spread = ca.DM(
            ca.Sparsity.triplet(
                3 * m, self.n_z, [int(i) for i in self._moving], list(range(self.n_z))
            ),
            self._half.ravel()[self._moving],
        )
        p = ca.DM(self._centre.ravel()) + ca.mtimes(spread, z)
        members = [(int(j), g) for g, group in enumerate(groups) for j in group]
        angles = []
        if groups:
            share = ca.DM(
                ca.Sparsity.triplet(m, self.n_u, [j for j, _ in members], [g for _, g in members]),
                1.0,
            )
            angles = [ca.mtimes(share, u)]
        k = ca.DM(np.asarray(stiffness, dtype=float).ravel())
        b = ca.DM(np.asarray(damping, dtype=float).ravel())
        return p, k, b, angles

    def _bounds(self, angle_bounds: np.ndarray, lbg, ubg) -> None:
        """Variable bounds (z in [−1, 1], the angles', τ ≥ 0, diag L ≥ 0) and row bounds."""
        factor = self._factor
        lower_l = np.array([]) if factor is None else factor.lower_bounds
        upper_l = np.array([]) if factor is None else factor.upper_bounds
        self._lbx = np.concatenate([-np.ones(self.n_z), angle_bounds[:, 0], [0.0], lower_l])
        self._ubx = np.concatenate([np.ones(self.n_z), angle_bounds[:, 1], [np.inf], upper_l])
        self._lbg, self._ubg = np.concatenate(lbg), np.concatenate(ubg)

    def _build_solver(
        self, x: ca.MX, tau: ca.MX, g: ca.MX, options: dict | None, casadi_options: dict | None
    ) -> None:
        self._x, self._g = x, g
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 500,
            "ipopt.tol": 1e-10,
        }
        for key, value in (options or {}).items():
            opts[f"ipopt.{key}"] = value
        opts.update(casadi_options or {})
        self._solver = ca.nlpsol("running", "ipopt", {"x": x, "f": tau, "g": g}, opts)

    @property
    def constraints(self) -> ca.Function:
        """(x) -> g, the constraint rows (for derivative checks; built on first use)."""
        return ca.Function("g", [self._x], [self._g])

    @property
    def jacobian(self) -> ca.Function:
        """(x) -> ∂g/∂x, CasADi's exact Jacobian (what IPOPT is given; built on first use)."""
        return ca.Function("jac_g", [self._x], [ca.jacobian(self._g, self._x)])

    # ------------------------------------------------------------------------ building
    def _gram_of(self, columns: ForceColumns) -> ca.MX:
        """(3, count) Gram entries (p·p, q·q, p·q) of the total floor force per column."""
        p, k, b, angles = self._design
        count = columns.data.shape[1]
        mapped = self._mounts.floor_force_map(count, self._method, self._order, gram=True)
        return mapped(p, k, b, *angles, ca.DM(columns.data))

    def _objective_rows(self, gram: ca.MX, kind: str, tau: ca.MX):
        """The epigraph rows of the objective columns (module notes), scaled by t₀."""
        t0 = self._t0
        pp, qq, pq = gram[0, :].T / t0**2, gram[1, :].T / t0**2, gram[2, :].T / t0**2
        count = gram.shape[1]
        if kind == "norm":
            return [pp + qq - tau**2], [np.full(count, -np.inf)], [np.zeros(count)]
        if kind != "peak":
            raise ValueError(f"kind must be 'norm' or 'peak', got {kind!r}")
        radius = ca.sqrt(((pp - qq) / 2) ** 2 + pq**2 + SMOOTHING**2)
        return [(pp + qq) / 2 + radius - tau**2], [np.full(count, -np.inf)], [np.zeros(count)]

    def _ratio_rows(self, objective: ForceColumns, ratio_limit, g, lbg, ubg) -> None:
        """|F|² / limit² ≤ 1 on the limit's ``norm`` columns (the objective's Gram entries
        when they are the objective's own columns)."""
        if ratio_limit is None:
            return
        columns, limit = ratio_limit
        gram = self._gram if columns is objective else self._gram_of(columns)
        g.append((gram[0, :] + gram[1, :]).T / float(limit) ** 2)
        lbg.append(np.full(columns.data.shape[1], -np.inf))
        ubg.append(np.ones(columns.data.shape[1]))

    def _frequency_rows(self, omega_max, z, u, g, lbg, ubg) -> ca.MX:
        """A(p, t) = L Lᵀ on the lower triangle (:func:`~.factor.slack_factor`) when ω_max is
        given; returns L's entries (none without)."""
        self._factor = None
        if omega_max is None:
            return ca.MX.sym("L", 0)
        p, k, _, angles = self._design
        slack = self._mounts.frequency_slack(omega_max)(p, k, *angles)
        self._slack = ca.Function("slack", [z, u], [slack])
        self._factor = slack_factor(slack)
        g.append(self._factor.rows)
        lbg.append(np.zeros(len(self._factor.tril[0])))
        ubg.append(np.zeros(len(self._factor.tril[0])))
        return self._factor.variables

    def _static_rows(self, load_ranges, max_static_deflection, tilt_limit, g, lbg, ubg) -> None:
        """Load ranges, static deflection and static tilt, each scaled by its limit."""
        p, k, _, angles = self._design
        m = self._mounts.n_free
        delta, load = self._mounts.static(p, k, *angles)
        if load_ranges is not None and np.isfinite(load_ranges).any():
            ranges = np.asarray(load_ranges, dtype=float).reshape(m, 2)
            scale = np.maximum(np.where(np.isfinite(ranges), np.abs(ranges), 0.0).max(axis=1), 1.0)
            g.append(load / ca.DM(scale))
            lbg.append(ranges[:, 0] / scale)
            ubg.append(ranges[:, 1] / scale)
        if max_static_deflection is not None:
            compression = self._mounts.compression(p, k, *angles)
            g.append(compression / float(max_static_deflection))
            lbg.append(np.full(compression.shape[0], -np.inf))
            ubg.append(np.ones(compression.shape[0]))
        if tilt_limit is not None:
            max_tilt, rows = tilt_limit
            for body_rows in (r for r in rows if len(r)):
                g.append(sum(delta[int(j)] ** 2 for j in body_rows) / float(max_tilt) ** 2)
                lbg.append(np.array([-np.inf]))
                ubg.append(np.array([1.0]))

    # --------------------------------------------------------------------------- using
    def scaled(self, positions: np.ndarray) -> np.ndarray:
        """z of positions (m, 3) [m], clipped to [−1, 1]."""
        flat, index = np.asarray(positions, dtype=float).ravel(), self._moving
        z = (flat[index] - self._centre.ravel()[index]) / self._half.ravel()[index]
        return np.clip(z, -1.0, 1.0)

    def positions(self, z: np.ndarray) -> np.ndarray:
        """Positions (m, 3) [m] of z."""
        flat = self._centre.ravel().copy()
        flat[self._moving] += self._half.ravel()[self._moving] * np.asarray(z, dtype=float)
        return flat.reshape(self._centre.shape)

    def value(self, z: np.ndarray, u: np.ndarray) -> float:
        """The objective on the program's columns at (z, u): max |F| or max peak force."""
        pp, qq, pq = np.array(self._value(z, u))
        if self._objective_kind == "norm":
            return float(np.sqrt(np.max(pp + qq)))
        half = 0.5 * (pp + qq)
        return float(
            np.sqrt(np.max(half + np.sqrt(np.maximum(0.25 * (pp - qq) ** 2 + pq**2, 0.0))))
        )

    def initial_point(self, positions: np.ndarray, angles: np.ndarray | None = None) -> np.ndarray:
        """Variables at positions (m, 3) and group angles (n_g,) [rad] (default: the model's):
        τ feasible, L from A ⪰ 0."""
        z = self.scaled(positions)
        u = np.clip(
            np.zeros(self.n_u) if angles is None else np.asarray(angles, dtype=float),
            self._lbx[self.n_z : self.n_z + self.n_u],
            self._ubx[self.n_z : self.n_z + self.n_u],
        )
        tau = self.value(z, u) / self._t0 * (1 + 1e-6)
        x = [z, u, [tau]]
        if self._factor is not None:
            x.append(self._factor.start(np.array(self._slack(z, u))))
        return np.concatenate(x)

    def solve(self, x0: np.ndarray) -> RunningOutcome:
        """Run IPOPT from x0."""
        start = time.perf_counter()
        result = self._solver(x0=x0, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
        elapsed = time.perf_counter() - start
        stats = self._solver.stats()
        x = np.array(result["x"]).ravel()
        z, u = x[: self.n_z], x[self.n_z : self.n_z + self.n_u]
        u = np.clip(
            u, self._lbx[self.n_z : self.n_z + self.n_u], self._ubx[self.n_z : self.n_z + self.n_u]
        )
        return RunningOutcome(
            x=x,
            positions=self.positions(z),
            angles=u,
            value=self.value(z, u),
            success=bool(stats.get("success", False)),
            status=str(stats.get("return_status", "unknown")),
            iterations=int(stats.get("iter_count", 0)),
            time_s=elapsed,
        )
