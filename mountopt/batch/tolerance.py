"""Screens under stiffness tolerance: every mount's stiffness anywhere within ±TOL
(rubber of ±5 Shore A), the one implementation behind ``solve --robust`` and the engine's
``robust_screen`` / ``feasible_share``.

Each mount's stiffness (and force–deflection curve, frequency table) is scaled by its own
factor a_s ∈ [1 − TOL, 1 + TOL]; damping is left as catalogued. What is proven, and how:

- **Isolation, linear mounts and non-decreasing tables: exact.** Stiffer mounts raise every
  natural frequency (Loewner order: C ⪯ C' ⇒ λ_i ≤ λ_i'; :attr:`BatchEvaluator.exact_corners`),
  so over the box each frequency sweeps exactly the interval between its values at the
  all-soft and the all-stiff corner.
- **Static limits (loads, compressions, tilt) and decoupling: every vertex of the box**, all
  2ⁿ of them up to n = :data:`MAX_EXHAUSTIVE_MOUNTS` mounts, batched. For mounts stiff along
  their load axis only (one rank-one term a_s k_s g_s g_sᵀ each), every static load and
  compression is a Möbius function (α + β a_s)/(1 + γ a_s), γ > 0, of each factor with the
  others fixed (Sherman–Morrison), hence monotone in each factor, so its extremes over the box
  lie at vertices and the vertex check is exact. With stiffness on several axes per mount the
  dependence is rational of higher degree: the vertex check is then what is verified (a dense
  interior grid on random 3–4-mount machines is in the tests), and it is said so; ``solve``
  then tries to prove its chosen design over the whole box by enclosures on sub-boxes
  (:mod:`mountopt.batch.enclosure`), and where that fails lists the assumption in
  ``search.assumed``.
- Above n = :data:`MAX_EXHAUSTIVE_MOUNTS`, a seeded random set of vertices is checked: the
  guarantee is **sampled** (:attr:`RobustCheck.exhaustive` is False and
  :meth:`RobustCheck.describe` says so), and solve reports such a design as ``feasible``,
  never ``optimal``.
- Mounts with force–deflection curves, and tables that fall with frequency: isolation is
  checked at the same vertices (vertex-checked, not proven by Loewner order).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .candidates import per_mount

if TYPE_CHECKING:
    from .engine import BatchEvaluator, Evaluation

__all__ = [
    "MAX_EXHAUSTIVE_MOUNTS",
    "RobustCheck",
    "feasible_share",
    "robust_screen",
    "tolerance_vertices",
]

#: Up to this many mounts every vertex of the tolerance box is checked (2¹⁶ = 65 536).
MAX_EXHAUSTIVE_MOUNTS = 16
#: Vertices checked above that, seeded.
SAMPLED_VERTICES = 1024
#: Screens per batched call (memory: this many n × n matrices, a few at a time).
BATCH = 16384


@dataclass(frozen=True)
class RobustCheck:
    """What a robust screen verified.

    Attributes
    ----------
    vertices : int
        Vertices of the tolerance box checked (including the two uniform ones).
    exhaustive : bool
        Every vertex was checked.
    static_exact : bool
        The vertex check is a proof for loads and compressions (one load axis per mount).
    isolation_exact : bool
        Isolation proven over the whole box (linear mounts, Loewner order).
    """

    vertices: int
    exhaustive: bool
    static_exact: bool
    isolation_exact: bool

    def describe(self) -> dict[str, Any]:
        """The guarantee in words, for ``margins.robust``."""
        if self.exhaustive:
            static = f"every vertex of the tolerance box ({self.vertices})"
            static += (
                "; exact: each load is monotone in each mount's factor"
                if self.static_exact
                else "; verified at the vertices (loads are not monotone in every stiffness "
                "for mounts stiff on several axes)"
            )
        else:
            static = (
                f"sampled: {self.vertices} seeded vertices of the tolerance box, not all of "
                "them; the guarantee is not proven"
            )
        isolation = (
            "exact (Loewner order: all-soft and all-stiff corners)"
            if self.isolation_exact
            else "at the same vertices (nonlinear mounts)"
        )
        return {"static": static, "isolation": isolation, "proven": self.proven}

    @property
    def proven(self) -> bool:
        """Every constraint holds over the whole box (not only at checked points)."""
        return self.exhaustive and self.static_exact and self.isolation_exact


def tolerance_vertices(n_mounts: int, seed: int = 0) -> tuple[np.ndarray, bool]:
    """Vertices of the box {0, 1}ⁿ to check, and whether they are all of them.

    Returns
    -------
    tuple
        (V, n) array of 0/1 (0: factor 1 − TOL, 1: 1 + TOL), the two uniform vertices
        included, and True when V = 2ⁿ.
    """
    if n_mounts <= MAX_EXHAUSTIVE_MOUNTS:
        index = np.arange(2**n_mounts)
        return ((index[:, None] >> np.arange(n_mounts)) & 1).astype(float), True
    rng = np.random.default_rng(seed)
    sample = rng.integers(0, 2, size=(SAMPLED_VERTICES, n_mounts)).astype(float)
    return np.unique(np.vstack([np.zeros(n_mounts), np.ones(n_mounts), sample]), axis=0), False


def _static_exact(evaluator: BatchEvaluator) -> bool:
    """The vertex check proves the static limits: every mount stiff along its load axis only
    (rank-one static term), no curves, and no tilt or decoupling limit (a norm of monotone
    functions, or a mode-shape share, need not peak at a vertex)."""
    design = evaluator.space.problem.design
    # Per mount and local axis, the size of its term G_saᵀ G_sa on the kept coordinates;
    # the static stiffness of a mount is rank one when only the load axis (y) contributes.
    size = np.abs(evaluator.layout.basis).max(axis=(2, 3))  # (m, 6)
    terms = evaluator.candidates.k * size[:, None, :]  # (m, T, 6)
    off_axis = np.delete(terms, 1, axis=2)
    scale = np.maximum(terms[..., 1:2], 1e-300)
    return (
        not evaluator.candidates.curves
        and bool(np.all(off_axis <= 1e-12 * scale))
        and design.max_tilt is None
        and design.min_decoupling is None
    )


def _vertex_flags(evaluator: BatchEvaluator, rows: np.ndarray, scale: np.ndarray) -> dict:
    """Constraint flags of designs at stiffness factors. Where the two uniform corners prove
    isolation (Loewner order, ``exact_corners``) and decoupling is not limited, only the
    static state is computed (no eigenvalues)."""
    design = evaluator.space.problem.design
    if not evaluator.exact_corners or design.min_decoupling is not None:
        e = evaluator.screen(rows, scale, frequencies=False)
        unjudged = np.zeros(len(rows), bool) if e.unjudged is None else e.unjudged
        return {
            "load": e.load_ok & ~unjudged,  # an unverified static point proves nothing
            "defl": e.deflection_ok,
            "tilt": e.tilt_ok,
            "dec": np.ones(len(rows), bool) if e.decoupling_ok is None else e.decoupling_ok,
            "iso": e.isolation_ok,
            "unjudged": unjudged,
        }
    state = evaluator.operating_point(rows, scale)
    choice = evaluator.space.mount_indices(rows)
    limits = per_mount(evaluator.candidates.load_range, choice)
    ones = np.ones(len(rows), dtype=bool)
    tilt = np.zeros(len(rows))
    for tilt_rows in evaluator.layout.tilt_rows:
        if tilt_rows:
            tilt = np.maximum(tilt, np.linalg.norm(state.coordinates[:, tilt_rows], axis=1))
    return {
        "load": np.all((state.load >= limits[..., 0]) & (state.load <= limits[..., 1]), axis=1)
        & ~state.unsettled,  # an unverified static point proves nothing
        "defl": ones
        if design.max_static_deflection is None
        else np.all(state.compression <= design.max_static_deflection, axis=1),
        "tilt": ones if design.max_tilt is None else tilt <= design.max_tilt,
        "dec": ones,
        "iso": ones,  # proven separately by the uniform corners
        "unjudged": state.unsettled.copy(),
    }


def _all_vertices_ok(
    evaluator: BatchEvaluator, choices: np.ndarray, factors: np.ndarray
) -> dict[str, np.ndarray]:
    """Per design: each constraint met at every vertex (batched over designs × vertices), and
    ``unjudged``: some vertex's static point not verified (then no flag of the design is a
    proof, so its robust verdict is left open)."""
    d, v = len(choices), len(factors)
    keys = ("load", "defl", "tilt", "dec", "iso")
    ok = {key: np.ones(d, dtype=bool) for key in keys}
    ok["unjudged"] = np.zeros(d, dtype=bool)
    per_call = max(1, BATCH // v)
    for start in range(0, d, per_call):
        part = choices[start : start + per_call]
        rows = np.repeat(part, v, axis=0)
        scale = np.tile(factors, (len(part), 1))
        flags = _vertex_flags(evaluator, rows, scale)
        for key in keys:
            ok[key][start : start + len(part)] = flags[key].reshape(len(part), v).all(axis=1)
        unjudged = flags["unjudged"].reshape(len(part), v).any(axis=1)
        ok["unjudged"][start : start + len(part)] = unjudged
    return ok


def robust_screen(
    evaluator: BatchEvaluator, group_choice: np.ndarray, tolerance: float, seed: int = 0
) -> tuple[Evaluation, RobustCheck]:
    """Screen requiring the constraints for every stiffness within ±tolerance per mount.

    Parameters
    ----------
    evaluator : BatchEvaluator
        Positions and design space.
    group_choice : numpy.ndarray
        Per-group candidate indices, (D, n_groups).
    tolerance : float
        Relative stiffness tolerance TOL [-].
    seed : int
        Seed of the vertex sample above :data:`MAX_EXHAUSTIVE_MOUNTS` mounts.

    Returns
    -------
    tuple
        The evaluation (nominal values, robust flags) and what was verified.
    """
    nominal = evaluator.screen(group_choice)
    gc = np.atleast_2d(group_choice)
    m = len(evaluator.space.mounts)
    vertices, exhaustive = tolerance_vertices(m, seed)
    factors = 1.0 - tolerance + 2.0 * tolerance * vertices
    linear = evaluator.exact_corners
    check = RobustCheck(len(vertices), exhaustive, _static_exact(evaluator), linear)
    alive = nominal.feasible.copy()  # only these can be robustly feasible
    rows = np.flatnonzero(alive)
    flags = {key: np.zeros(len(gc), dtype=bool) for key in ("iso", "load", "defl", "tilt", "dec")}
    unjudged = np.zeros(len(gc), dtype=bool) if nominal.unjudged is None else nominal.unjudged
    if rows.size:
        sub = gc[rows]
        ok = _all_vertices_ok(evaluator, sub, factors)
        windows = evaluator.isolation_windows
        if linear and windows:
            soft = evaluator.screen(sub, np.full((len(sub), m), 1.0 - tolerance)).frequency_hz
            stiff = evaluator.screen(sub, np.full((len(sub), m), 1.0 + tolerance)).frequency_hz
            ok["iso"] = np.ones(len(sub), dtype=bool)
            for lo, hi in windows:  # every forcing range's window
                ok["iso"] &= ~np.any((stiff >= lo) & (soft <= hi), axis=1)
        for key in flags:
            flags[key][rows] = ok[key]
        unjudged = unjudged.copy()
        unjudged[rows] |= ok["unjudged"]
    dead = ~alive
    flags["iso"][dead] = nominal.isolation_ok[dead]
    flags["load"][dead] = nominal.load_ok[dead]
    flags["defl"][dead] = nominal.deflection_ok[dead]
    flags["tilt"][dead] = nominal.tilt_ok[dead]
    if nominal.decoupling_ok is not None:
        flags["dec"][dead] = nominal.decoupling_ok[dead]
    evaluation = replace(
        nominal,
        isolation_ok=flags["iso"] & nominal.isolation_ok,
        load_ok=flags["load"] & nominal.load_ok,
        deflection_ok=flags["defl"] & nominal.deflection_ok,
        tilt_ok=flags["tilt"] & nominal.tilt_ok,
        decoupling_ok=None
        if nominal.decoupling_ok is None
        else flags["dec"] & nominal.decoupling_ok,
        unjudged=unjudged if unjudged.any() else nominal.unjudged,
    )
    return evaluation, check


def feasible_share(
    evaluator: BatchEvaluator,
    group_choice: np.ndarray,
    tolerance: float,
    samples: int = 1000,
    seed: int = 0,
) -> dict[str, Any]:
    """Yield of one design: the share of mount sets within ±tolerance that keep it feasible.

    The mount sets are ``samples`` uniform draws (each stiffness independently) **and** the
    vertices of the tolerance box (all up to :data:`MAX_EXHAUSTIVE_MOUNTS` mounts, else a
    seeded sample): uniform draws almost never reach the corners, where loads are extreme.

    Returns
    -------
    dict
        ``tolerance``, ``samples`` (uniform draws), ``corners`` (vertices included),
        ``corners_feasible``, ``feasible_share`` over draws and corners together [-], and
        ``uniform_share`` over the draws alone [-], and ``unjudged``: the mount sets whose
        static point was not verified (curve types, very rare), counted as not feasible, so
        with any the shares are lower bounds.
    """
    m = len(evaluator.space.mounts)
    rng = np.random.default_rng(seed)
    draws = rng.uniform(1.0 - tolerance, 1.0 + tolerance, size=(samples, m))
    vertices, _ = tolerance_vertices(m, seed)
    corners = 1.0 - tolerance + 2.0 * tolerance * vertices
    factors = np.vstack([draws, corners])
    ok = np.empty(len(factors), dtype=bool)
    unjudged = np.zeros(len(factors), dtype=bool)
    choice = np.atleast_2d(group_choice)
    for start in range(0, len(factors), BATCH):
        part = factors[start : start + BATCH]
        screen = evaluator.screen(np.repeat(choice, len(part), axis=0), part, frequencies=False)
        ok[start : start + len(part)] = screen.feasible
        if screen.unjudged is not None:
            unjudged[start : start + len(part)] = screen.unjudged
    return {
        "tolerance": tolerance,
        "samples": samples,
        "corners": len(corners),
        "corners_feasible": int(ok[samples:].sum()),
        "feasible_share": float(ok.mean()),
        "uniform_share": float(ok[:samples].mean()) if samples else None,
        "unjudged": int(unjudged.sum()),
    }
