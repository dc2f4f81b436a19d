"""Decoupling roll about the torque-roll axis with the mounts' inclination free (IPOPT).

The program chooses the tilt angles of the mounts that declare ``tilt = {min, max}`` and the
positions of those with a ``region``, for the catalogue types as written, to minimise the roll
coupling of :func:`mountopt.dynamics.inclination.roll_coupling` (``"focal"``: the elastic
centre on the TRA; ``"roll"``: the TRA roll a mode), subject to

- every mount's static load inside its type's load range (:meth:`SymbolicMounts.static`);
- optionally every suspension mode ≤ ω_max, by the whitened slack A(p, k, t) = L Lᵀ with an
  auxiliary lower-triangular L (OPTIMISATION-NOTES: the formulation that works);
- mirror-paired mounts (``design.pairs``) at the same angle (a mirror image: give the pair
  mirrored tilt axes).

The derivatives are CasADi's exact ones. The problem is not convex: the answer is a local
optimum, said so, and re-checked with the numpy kernel before it is returned.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..dynamics.assembly import assemble
from ..dynamics.inclination import roll_coupling, roll_motion, translational_rows
from ..dynamics.modes import undamped_modes
from .factor import slack_factor
from .model import SymbolicMounts

__all__ = ["RollProgram", "RollResult", "decouple_roll"]


@dataclass(frozen=True)
class RollResult:
    """Outcome of :func:`decouple_roll`, re-checked with the numpy kernel.

    Attributes
    ----------
    status : {"locally optimal", "not converged", "rejected"}
        IPOPT's verdict; ``rejected`` when the kernel's re-check fails a constraint.
    kind : str
        ``"focal"`` or ``"roll"``.
    coupling : float
        The kernel's :func:`roll_coupling` at the answer [-].
    coupling_start : float
        The same for the design as written [-].
    angles_rad : dict
        Mount name → absolute tilt angle [rad], for the mounts with a tilt.
    positions_m : dict
        Mount name → position [m], for the free mounts.
    frequency_hz : tuple of float
        Natural frequencies of the answer (kernel) [Hz].
    message : str
        IPOPT's return status and what the re-check found.
    iterations : int
        IPOPT iterations.
    seconds : float
        Wall time [s].
    """

    status: str
    kind: str
    coupling: float
    coupling_start: float
    angles_rad: dict[str, float]
    positions_m: dict[str, tuple[float, float, float]]
    frequency_hz: tuple[float, ...]
    message: str
    iterations: int
    seconds: float


class RollProgram:
    """The NLP in angles and positions; see the module notes.

    Parameters
    ----------
    model : Model
        The kernel model of the design as written.
    free : sequence of int
        Element indices of the mounts whose angle or position may change.
    tilt_axes : sequence of (numpy.ndarray or None)
        Per free mount, its tilt axis (None: fixed axes).
    angle_bounds : numpy.ndarray
        (m, 2) bounds of each free mount's angle relative to the model's axes [rad]
        (0, 0 for a fixed one).
    position_bounds : numpy.ndarray
        (m, 3, 2) bounds of each free mount's position [m] (equal for a fixed one).
    torque_axis : numpy.ndarray
        Axis of the driving torque [-].
    kind : {"focal", "roll"}
        The coupling minimised.
    load_ranges : sequence of (tuple or None)
        Per free mount, its static-load range [N].
    same_angle : sequence of (int, int)
        Pairs of free-mount indices whose absolute angles must be equal.
    angle_offsets : numpy.ndarray
        (m,) each free mount's angle in the model [rad] (absolute = offset + t).
    omega_max : float or None
        Highest allowed suspension frequency [rad/s].
    """

    def __init__(
        self,
        model,
        free: Sequence[int],
        tilt_axes: Sequence[np.ndarray | None],
        angle_bounds: np.ndarray,
        position_bounds: np.ndarray,
        torque_axis: np.ndarray,
        kind: str,
        load_ranges: Sequence[tuple[float, float] | None],
        same_angle: Sequence[tuple[int, int]] = (),
        angle_offsets: np.ndarray | None = None,
        omega_max: float | None = None,
    ) -> None:
        self.mounts = SymbolicMounts(model, free, tilt_axes)
        m = self.mounts.n_free
        self.kind = kind
        stiffness = ca.DM(self.mounts.stiffness0.ravel())
        p, t = ca.SX.sym("p", 3 * m), ca.SX.sym("t", m)
        c = self.mounts.stiffness(p, stiffness, t)
        psi = roll_motion(model, torque_axis)
        rows = translational_rows(model)
        mass = model.mass_matrix()
        self.objective = ca.Function("coupling", [p, t], [_coupling(c, mass, psi, rows, kind)])
        g, lbg, ubg = [], [], []
        loads = self.mounts.static(p, stiffness, t)[1]
        for j, rng in enumerate(load_ranges):
            if rng is not None:
                scale = max(abs(rng[0]), abs(rng[1]), 1.0)
                g.append(loads[j] / scale)
                lbg.append(rng[0] / scale)
                ubg.append(rng[1] / scale)
        offsets = np.zeros(m) if angle_offsets is None else np.asarray(angle_offsets, float)
        for a, b in same_angle:
            g.append(t[a] - t[b])
            lbg.append(offsets[b] - offsets[a])
            ubg.append(offsets[b] - offsets[a])
        x = ca.vertcat(t, p)
        lbx = [np.asarray(angle_bounds, float)[:, 0], np.asarray(position_bounds)[..., 0].ravel()]
        ubx = [np.asarray(angle_bounds, float)[:, 1], np.asarray(position_bounds)[..., 1].ravel()]
        self._factor = None
        if omega_max is not None:
            slack = self.mounts.frequency_slack(omega_max)(p, stiffness, t)
            self._factor = factor = slack_factor(slack)
            g.append(factor.rows)
            lbg.extend([0.0] * factor.rows.shape[0])
            ubg.extend([0.0] * factor.rows.shape[0])
            x = ca.vertcat(x, factor.variables)
            lbx.append(factor.lower_bounds)
            ubx.append(factor.upper_bounds)
            self._slack = ca.Function("slack", [p, t], [slack])
        self.n_t, self.n_p = m, 3 * m
        self._lbx, self._ubx = np.concatenate(lbx), np.concatenate(ubx)
        self._lbg, self._ubg = np.array(lbg, dtype=float), np.array(ubg, dtype=float)
        f = self.objective(p, t)
        self.nlp = {"x": x, "f": f, "g": ca.vertcat(*g) if g else ca.SX(0, 1)}
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": 500,
            "ipopt.tol": 1e-12,
        }
        self._solver = ca.nlpsol("roll", "ipopt", self.nlp, opts)
        #: Gradient of the objective in (t, p), for derivative checks.
        self.gradient = ca.Function("gradient", [p, t], [ca.gradient(f, ca.vertcat(t, p))])

    def initial_point(self, positions: np.ndarray, angles: np.ndarray) -> np.ndarray:
        """Variables at given positions (m, 3) and relative angles (m,); L from the slack."""
        p = np.asarray(positions, float).ravel()
        t = np.asarray(angles, float)
        x = [t, p]
        if self._factor is not None:
            x.append(self._factor.start(np.array(self._slack(p, t))))
        return np.concatenate(x)

    def solve(self, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool, str, int]:
        """Run IPOPT: (relative angles, positions (m, 3), success, status, iterations)."""
        result = self._solver(x0=x0, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
        stats = self._solver.stats()
        x = np.array(result["x"]).ravel()
        t = x[: self.n_t]
        p = x[self.n_t : self.n_t + self.n_p].reshape(-1, 3)
        return (
            t,
            p,
            bool(stats.get("success", False)),
            str(stats.get("return_status", "unknown")),
            int(stats.get("iter_count", 0)),
        )


def _coupling(c, mass: np.ndarray, psi: np.ndarray, rows: np.ndarray, kind: str):
    """:func:`roll_coupling` in CasADi (the same formula, symbolic C)."""
    psi_dm = ca.DM(psi)
    c_psi = ca.mtimes(c, psi_dm)
    energy = ca.dot(psi_dm, c_psi)
    if kind == "focal":
        force = c_psi[[int(r) for r in rows]]
        trace = sum(c[int(r), int(r)] for r in rows)
        return ca.dot(force, force) / (energy * trace)
    if kind == "roll":
        m_psi = mass @ psi
        lam = energy / float(psi @ m_psi)
        r = c_psi - lam * ca.DM(m_psi)
        return ca.dot(r, ca.mtimes(ca.DM(np.linalg.inv(mass)), r)) / (lam**2 * float(psi @ m_psi))
    raise ValueError(f"kind must be 'focal' or 'roll', got {kind!r}")


def decouple_roll(
    problem, kind: str = "focal", omega_max: float | None = None, starts: int = 9
) -> RollResult:
    """Choose the free tilt angles (and positions in regions) that decouple roll about the TRA.

    Parameters
    ----------
    problem : Problem
        A validated problem with ``analysis.torque_axis`` and at least one mount with
        ``tilt = {min, max}`` or a ``region``; the catalogue types are those as written.
    kind : {"focal", "roll"}
        Elastic centre on the TRA, or the TRA roll a mode.
    omega_max : float, optional
        Highest allowed suspension frequency [rad/s]; by default the lowest forcing range's
        window edge (its f_lo / required ratio), so that every mode lies below every window.
    starts : int
        IPOPT runs from angles spread evenly over each free angle's range (the same fraction
        for all); the best answer that passes the kernel's re-check is returned. The feasible
        angles need not form one interval (frequencies rise and fall with the angle), so one
        start can end on the wrong piece.

    Returns
    -------
    RollResult
        The best of the starts, re-checked with the numpy kernel: locally optimal, not proven
        global (the starts sample the angle ranges; a dense scan is the check, see the tests).

    Raises
    ------
    ValueError
        Without a torque axis or any free angle or position.
    """
    from ..analysis.build import build_study

    start = time.perf_counter()
    if problem.analysis.torque_axis is None:
        raise ValueError("decoupling roll needs analysis.torque_axis (the crank or spindle axis)")
    study = build_study(problem)
    free = _FreeMounts.of(problem, study)
    if omega_max is None and study.forcing_ranges:
        lowest = min(r.frequency_range_hz[0] for r in study.forcing_ranges)
        omega_max = 2 * np.pi * lowest / study.isolation_ratio
    program = RollProgram(
        study.model,
        free.elements,
        free.axes,
        free.bounds,
        free.boxes,
        np.asarray(problem.analysis.torque_axis),
        kind,
        free.load_ranges,
        free.pairs,
        free.offsets,
        omega_max,
    )
    positions0 = np.array([study.model.elements[s].position for s in free.elements])
    best = None
    for fraction in np.linspace(0.0, 1.0, starts):
        t0 = free.bounds[:, 0] + fraction * (free.bounds[:, 1] - free.bounds[:, 0])
        t, p, success, status, iterations = program.solve(program.initial_point(positions0, t0))
        angles, positions = free.design(t, p)
        outcome = _checked(
            problem,
            kind,
            angles,
            positions,
            success,
            status,
            iterations,
            omega_max,
            time.perf_counter() - start,
        )
        rank = (outcome.status != "locally optimal", outcome.coupling)
        if best is None or rank < best[0]:
            best = (rank, outcome)
    return best[1]


@dataclass(frozen=True)
class _FreeMounts:
    """The mounts whose angle or position the program chooses, and their bounds."""

    names: tuple[str, ...]
    tilted: tuple[bool, ...]
    elements: tuple[int, ...]
    axes: tuple[np.ndarray | None, ...]
    bounds: np.ndarray  # (m, 2) angle relative to the design angle [rad]
    offsets: np.ndarray  # (m,) design angle [rad]
    boxes: np.ndarray  # (m, 3, 2) position bounds [m]
    load_ranges: tuple[tuple[float, float] | None, ...]
    pairs: tuple[tuple[int, int], ...]

    @classmethod
    def of(cls, problem, study) -> _FreeMounts:
        mount_rows = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        chosen = [
            j
            for j, m in enumerate(problem.mounts)
            if m.region is not None or (m.tilt is not None and m.tilt.min is not None)
        ]
        if not chosen:
            raise ValueError("no mount has a free tilt (tilt min/max) or a region")
        specs = [problem.mounts[j] for j in chosen]
        offsets = np.array([0.0 if m.tilt is None else m.tilt.design_angle for m in specs])
        bounds = np.array(
            [
                (m.tilt.min - a, m.tilt.max - a)
                if m.tilt is not None and m.tilt.min is not None
                else (0.0, 0.0)
                for m, a in zip(specs, offsets, strict=True)
            ]
        )
        boxes = np.array(
            [
                np.stack([m.region.min, m.region.max], axis=1)
                if m.region is not None
                else np.stack([m.at, m.at], axis=1)
                for m in specs
            ],
            dtype=float,
        )
        index = {m.name: i for i, m in enumerate(specs)}
        return cls(
            tuple(m.name for m in specs),
            tuple(m.tilt is not None for m in specs),
            tuple(mount_rows[j] for j in chosen),
            tuple(None if m.tilt is None else np.asarray(m.tilt.axis) for m in specs),
            bounds,
            offsets,
            boxes,
            tuple(study.mounts[j].load_range for j in chosen),
            tuple(
                (index[a], index[b]) for a, b in problem.design.pairs if a in index and b in index
            ),
        )

    def design(self, t: np.ndarray, p: np.ndarray) -> tuple[dict, dict]:
        """(mount → absolute angle, mount → position) of program variables t, p (m, 3)."""
        angles = {
            name: float(self.offsets[i] + t[i])
            for i, name in enumerate(self.names)
            if self.tilted[i]
        }
        positions = {name: tuple(float(v) for v in p[i]) for i, name in enumerate(self.names)}
        return angles, positions


def _kernel_coupling(model, torque_axis, kind: str) -> tuple[float, np.ndarray]:
    matrices = assemble(model)
    psi = roll_motion(model, torque_axis)
    value = roll_coupling(matrices.stiffness, matrices.mass, psi, translational_rows(model), kind)
    return value, undamped_modes(matrices.mass, matrices.stiffness).frequency_hz


def _checked(problem, kind, angles, positions, success, status, iterations, omega_max, seconds):
    """Re-check the answer with the numpy kernel: loads, frequencies, the coupling."""
    from ..analysis.analyze import suspension_count
    from ..analysis.build import build_study
    from ..analysis.statics import static_summary

    axis = np.asarray(problem.analysis.torque_axis)
    start_value, _ = _kernel_coupling(build_study(problem).model, axis, kind)
    study = build_study(
        problem, positions={k: np.array(v) for k, v in positions.items()}, angles=angles
    )
    value, freqs = _kernel_coupling(study.model, axis, kind)
    problems = []
    statics = static_summary(study)
    for s, info in enumerate(study.mounts):
        rng = info.load_range
        load = float(statics.load[s])
        if rng is not None and not rng[0] * (1 - 1e-6) <= load <= rng[1] * (1 + 1e-6):
            problems.append(
                f"mount {info.name} carries {load:.0f} N outside [{rng[0]:.0f}, {rng[1]:.0f}] N"
            )
    suspension = np.sort(freqs)[: suspension_count(study.model)]
    if omega_max is not None and suspension.max() > omega_max / (2 * np.pi) * (1 + 1e-6):
        problems.append(
            f"a suspension mode at {suspension.max():.3f} Hz lies above "
            f"{omega_max / (2 * np.pi):.3f} Hz"
        )
    if problems:
        verdict = "rejected"
    else:
        verdict = "locally optimal" if success else "not converged"
    message = f"IPOPT: {status}" + (
        "; kernel re-check: " + "; ".join(problems) if problems else "; kernel re-check passed"
    )
    return RollResult(
        verdict,
        kind,
        value,
        start_value,
        angles,
        positions,
        tuple(float(f) for f in freqs),
        message,
        iterations,
        seconds,
    )
