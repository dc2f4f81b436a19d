"""Static operating point of a batch of designs under gravity (linear and curve types).

Linear mounts: one batched solve C δ = F_g. Mounts with a force–deflection curve: batched
Newton steps with the curve's tangent on the load axis (as the kernel's
``dynamics.nonlinear.operating_point``), from the secant at each type's mean load; a point
Newton settles is final when it meets the residual test. Any other design takes a batched
secant iteration on the load-axis stiffness from its nominal stiffness (each curve mount's
load-axis value is F(d)/d at its current compression, the other axes scaled by the tangent)
that stops when one step changes none of its values by 1e-13. Only the designs not yet
accepted iterate (a per-design active set). Every curve-type point is then verified by its
equilibrium residual (:mod:`mountopt.batch.verify`); one that fails is solved again by the
kernel's damped Newton, and one the kernel cannot solve either is flagged ``unsettled``, never
returned as if verified. The dynamic stiffness at the
operating point is the curve's slope times ``dynamic_ratio`` (DESIGN §5, "Nonlinear mounts").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.support import free_motions_of, solve_on_complement
from .candidates import CandidateTables, per_mount
from .layout import WhitenedLayout
from .verify import equilibrium_met, kernel_points

__all__ = ["StaticState", "static_state"]

_SECANT_ITERATIONS = 60
_SECANT_RTOL = 1e-13
# Newton settles the random and genset designs of tests/batch/test_statics_curves.py in 4-7.
_NEWTON_ITERATIONS = 20


@dataclass(frozen=True)
class StaticState:
    """Static operating point of D designs.

    Attributes
    ----------
    coordinates : numpy.ndarray
        Static displacement of the coordinates, (D, n) [m, rad].
    load : numpy.ndarray
        Load along each mount's load axis, compression positive, (D, m) [N].
    compression : numpy.ndarray
        Compression of each mount along its load axis, (D, m) [m].
    stiffness : numpy.ndarray
        Dynamic stiffness of each mount at the operating point, (D, m, 6) [N/m, N m/rad]:
        the catalogue values times the scale; for a curve type the translational axes scaled
        by scale · F'(d) · dynamic_ratio / k_y.
    free_count : numpy.ndarray
        Number of free motions of each design (found from the structure,
        :func:`mountopt.dynamics.support.free_motions_of`), (D,); its lowest that many natural
        frequencies are exactly 0 Hz.
    unsettled : numpy.ndarray
        Designs whose static point neither the batched iteration nor the kernel's damped
        Newton found to the residual bound (:mod:`mountopt.batch.verify`), (D,): their values
        are not verified and nothing may be concluded from them. A design that cannot carry
        the machine (gravity moves a free motion) is not unsettled: it is proven not carried.
    """

    coordinates: np.ndarray
    load: np.ndarray
    compression: np.ndarray
    stiffness: np.ndarray
    free_count: np.ndarray
    unsettled: np.ndarray


def _scale(choice: np.ndarray, scale: np.ndarray | None) -> np.ndarray:
    if scale is None:
        return np.ones(choice.shape)
    return np.broadcast_to(np.asarray(scale, dtype=float), choice.shape)


def static_state(
    layout: WhitenedLayout,
    tables: CandidateTables,
    choice: np.ndarray,
    scale: np.ndarray | None = None,
) -> StaticState:
    """Static loads, compressions and dynamic stiffness of a batch of designs.

    Parameters
    ----------
    layout : WhitenedLayout
        The layout.
    tables : CandidateTables
        The candidates' catalogue values.
    choice : numpy.ndarray
        Per-mount candidate indices, (D, m).
    scale : numpy.ndarray, optional
        Per design and mount, a factor on the type's stiffness and curve forces (rubber
        tolerance), (D, m) or (m,); default 1.
    """
    factor = _scale(choice, scale)
    k_nominal = per_mount(tables.k, choice) * factor[..., None]
    curved = tables.has_curve(choice)
    k_static = k_nominal.copy()
    index, bases = _free_motions(layout, k_nominal)
    free_count = np.array([b.shape[1] for b in bases], dtype=int)[index]
    # Local translations of every mount, G_s δ, as one product: (m·3, n); strains (D, m, 3).
    translational = layout.jacobians[:, :3].reshape(-1, layout.jacobians.shape[-1])
    unsettled = np.zeros(len(choice), dtype=bool)
    if not curved.any():
        delta, compression = _solve(layout, k_static, index, bases, translational)
    else:
        start = per_mount(_start_stiffness(layout, tables), choice) * factor[..., None]
        k_static, delta, compression, settled = _newton(
            layout, tables, choice, factor, start, (index, bases), translational
        )
        # A point Newton settled is final when it meets the residual test; every other
        # design takes the secant iteration from its nominal stiffness (the old rule).
        accepted = settled & equilibrium_met(layout, k_static, delta)
        rest = np.flatnonzero(~accepted)
        k_static[rest] = k_nominal[rest]
        design, state = (choice, factor), (delta, compression, k_static)
        _secant(layout, tables, design, state, rest, (index, bases), translational)
        rows = np.flatnonzero(curved.any(axis=1) & ~accepted & _carried(layout, index, bases))
        unsettled[rows] = _verified(layout, tables, design, state, rows, translational)
    load = k_static[..., 1] * compression
    k_dynamic = k_nominal.copy()
    for (s, t), curve in tables.curves.items():
        sel = choice[:, s] == t
        if sel.any():
            ratio = (
                factor[sel, s]
                * curve.tangent(compression[sel, s])
                * tables.dynamic_ratio[s, t]
                / tables.k[s, t, 1]
            )
            k_dynamic[sel, s, :3] = tables.k[s, t, :3] * ratio[:, None]
    return StaticState(delta, load, compression, k_dynamic, free_count, unsettled)


def _secant(layout, tables, design, state, active, free, translational) -> None:
    """The secant iteration on the designs ``active``, in place on ``state`` = (delta,
    compression, k_static): each curve mount's load-axis value F(d)/d at its compression, until
    one step changes none of a design's values by ``_SECANT_RTOL`` (each design stops on its
    own) or ``_SECANT_ITERATIONS`` steps; k_static is left at the secant of the last
    compressions."""
    (choice, factor), (delta, compression, k_static), (index, bases) = design, state, free
    if not active.size:
        return
    delta[active], compression[active] = _solve(
        layout, k_static[active], index[active], bases, translational
    )
    for _ in range(_SECANT_ITERATIONS - 1):
        updated = _secant_update(
            tables, choice[active], factor[active], compression[active], k_static[active]
        )
        change = _relative_change(updated, k_static[active])
        k_static[active] = updated
        active = active[change >= _SECANT_RTOL]  # nan (not carried) leaves too
        if not active.size:
            return
        delta[active], compression[active] = _solve(
            layout, k_static[active], index[active], bases, translational
        )
    # the last iteration's secant values, as the batch-wide loop left them
    k_static[active] = _secant_update(
        tables, choice[active], factor[active], compression[active], k_static[active]
    )


def _start_stiffness(layout: WhitenedLayout, tables: CandidateTables) -> np.ndarray:
    """Newton's starting stiffness per mount and candidate, (m, T, 6): for a curve type its
    secant and tangent ratio at the mean load W/m (a closer start than the catalogue
    values, which saves about one Newton step), the catalogue values elsewhere. Only the
    start: the answer is the equilibrium, which is unique (every curve increases)."""
    cache = layout.__dict__.setdefault("_start_cache", {})
    if id(tables) not in cache:
        model = layout.model
        weight = model.gravity * sum(b.mass for b in model.bodies)
        k = tables.k.copy()
        for (s, t), curve in tables.curves.items():
            d = curve.compression_at(weight / len(layout.mount_elements))
            if 1e-12 < d < np.inf:
                k[s, t, :3] = tables.k[s, t, :3] * float(curve.tangent(d)) / tables.k[s, t, 1]
                k[s, t, 1] = float(curve.force(d)) / d
        cache[id(tables)] = (tables, k)
    return cache[id(tables)][1]


def _carried(layout: WhitenedLayout, index: np.ndarray, bases: list) -> np.ndarray:
    """Whether each design's mounts carry the machine: gravity does no work on any of its
    free motions (else it has no static state, as :func:`_static_coordinates` gives), (D,)."""
    gravity = layout.gravity
    scale = 1e-9 * np.linalg.norm(gravity)
    ok = np.array([not np.any(np.abs(b.T @ gravity) > scale) for b in bases], dtype=bool)
    return ok[index] if len(bases) else np.zeros(len(index), dtype=bool)


def _verified(layout, tables, design, state, rows, translational) -> np.ndarray:
    """Check the static points of ``rows`` by their residual; solve the failing ones again by
    the kernel (:mod:`mountopt.batch.verify`), in place. Which of ``rows`` stay unsettled.

    ``design`` is (choice, factor), ``state`` the arrays (delta, compression, k_static)
    updated in place for the designs the kernel solves.
    """
    choice, factor = design
    delta, compression, k_static = state
    # k_static is the secant at the compressions of delta (the loop's last update), so
    # k_static · strain is every curve's force there.
    bad = rows[~equilibrium_met(layout, k_static[rows], delta[rows])]
    unsettled = np.zeros(len(rows), dtype=bool)
    if not bad.size:
        return unsettled
    solved_delta, solved = kernel_points(layout, tables, choice[bad], factor[bad])
    fixed = bad[solved]
    delta[fixed] = solved_delta[solved]
    strain = (delta[fixed] @ translational.T).reshape(len(fixed), len(layout.jacobians), 3)
    compression[fixed] = -strain[..., 1]
    k_static[fixed] = _secant_update(
        tables, choice[fixed], factor[fixed], compression[fixed], k_static[fixed]
    )
    unsettled[np.searchsorted(rows, bad[~solved])] = True
    return unsettled


def _solve(
    layout: WhitenedLayout,
    k_static: np.ndarray,
    index: np.ndarray,
    bases: list,
    translational: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Static coordinates (D, n) [m, rad] and mount compressions (D, m) [m] of designs with
    static stiffness ``k_static`` (D, m, 6) and free-motion bases ``bases[index]``."""
    c = layout.stiffness(k_static, whitened=False)
    delta = _static_coordinates(layout, c, index, bases)
    strain = (delta @ translational.T).reshape(len(delta), len(layout.jacobians), 3)
    return delta, -strain[..., 1]


def _relative_change(new: np.ndarray, old: np.ndarray) -> np.ndarray:
    """Per design the largest relative change of its mount stiffness values, (D,) [-]."""
    ratio = np.abs(new - old) / np.maximum(np.abs(old), 1e-300)
    return ratio.reshape(len(ratio), -1).max(axis=1) if len(ratio) else np.zeros(0)


def _newton(
    layout: WhitenedLayout,
    tables: CandidateTables,
    choice: np.ndarray,
    factor: np.ndarray,
    k_static: np.ndarray,
    free: tuple[np.ndarray, list],
    translational: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Static points by batched Newton steps from the stiffness ``k_static`` (D, m, 6).

    Each step solves C_t δ' = F_g − (C_s − C_t) δ with C_t the tangent stiffness (the load
    axis of each curve mount at F'(d), as in :func:`mountopt.dynamics.nonlinear.operating_point`)
    and C_s the secant one, so the internal force C_s δ is Σ G_sᵀ f_s(G_s δ) exactly. A design
    is settled when its secant values change by less than ``_SECANT_RTOL``; its secant
    stiffness is then that at the compressions of its δ, so :func:`static_state` can test
    its residual directly. A design Newton does not settle (budget spent, a singular tangent,
    or a non-finite value) goes to the secant iteration from its nominal stiffness.

    Returns
    -------
    tuple of numpy.ndarray
        Secant stiffness (D, m, 6), δ (D, n), compressions (D, m) and settled (D,).
    """
    index, bases = free
    k_static = k_static.copy()
    delta, compression = _solve(layout, k_static, index, bases, translational)
    active = np.arange(len(choice))
    for _ in range(_NEWTON_ITERATIONS):
        k_s, k_t = _curve_values(
            tables, choice[active], factor[active], compression[active], k_static[active]
        )
        change = _relative_change(k_s, k_static[active])
        k_static[active] = k_s
        moving = change >= _SECANT_RTOL
        active, k_s, k_t = active[moving], k_s[moving], k_t[moving]
        if not active.size:
            break
        c_t = layout.stiffness(k_t, whitened=False)
        # (C_s − C_t) δ: secant and tangent differ only on the load axes (y), so it is
        # Σ_s (k_s,y − k_t,y) G_syᵀ (G_sy δ), without assembling C_s.
        load_axis = layout.jacobians[:, 1]  # (m, n)
        excess = (k_s[..., 1] - k_t[..., 1]) * (delta[active] @ load_axis.T)
        rhs = layout.gravity - excess @ load_axis
        try:
            delta[active] = _static_coordinates(layout, c_t, index[active], bases, rhs)
        except np.linalg.LinAlgError:  # a singular tangent (a flat curve): no Newton here
            break
        strain = (delta[active] @ translational.T).reshape(len(active), -1, 3)
        compression[active] = -strain[..., 1]
    settled = np.isfinite(k_static).all(axis=(1, 2)) & np.isfinite(delta).all(axis=1)
    settled[active] = False
    return k_static, delta, compression, settled


def _free_motions(layout: WhitenedLayout, k_mounts: np.ndarray) -> tuple[np.ndarray, list]:
    """Per design the index of its free-motion basis, and the bases (dynamics.support).

    Free motions depend only on which stiffness entries are zero, so designs are grouped by
    that pattern and each pattern is analysed once (cached on the layout).
    """
    model = layout.model
    cache = layout.__dict__.setdefault("_free_cache", {})
    element_k6 = np.array([e.stiffness6 for e in model.elements]).reshape(-1, 6)
    zero = k_mounts == 0.0
    if (zero == zero[:1]).all():  # one pattern for the whole batch (the common case)
        full = element_k6.copy()
        full[layout.mount_elements] = k_mounts[0] if len(k_mounts) else 0.0
        patterns = (full != 0.0).reshape(1, -1)
        index = np.zeros(len(k_mounts), dtype=int)
    else:
        full = np.broadcast_to(element_k6, (len(k_mounts), *element_k6.shape)).copy()
        full[:, layout.mount_elements] = k_mounts
        nonzero = (full != 0.0).reshape(len(full), -1)
        patterns, index = np.unique(nonzero, axis=0, return_inverse=True)
    bases = []
    for p in patterns:
        key = p.tobytes()
        if key not in cache:
            cache[key] = free_motions_of(model, p.reshape(-1, 6).astype(float)).vectors
        bases.append(cache[key])
    return index.reshape(-1), bases


def _static_coordinates(
    layout: WhitenedLayout,
    c: np.ndarray,
    index: np.ndarray,
    bases: list,
    rhs: np.ndarray | None = None,
) -> np.ndarray:
    """δ_st = C⁻¹ F_g per design (D, n); nan for a design whose mounts leave a free motion
    that gravity moves (it cannot carry the machine). ``rhs`` (D, n), default F_g, replaces
    F_g on the right-hand side (a Newton step); it must do no work on a free motion."""
    gravity = layout.gravity
    rhs = np.broadcast_to(gravity, (len(c), len(gravity))) if rhs is None else rhs
    delta = np.full((len(c), len(gravity)), np.nan)
    for p, basis in enumerate(bases):
        sel = index == p
        if not sel.any():
            continue
        work = np.abs(basis.T @ gravity)
        if np.any(work > 1e-9 * np.linalg.norm(gravity)):
            continue  # gravity moves a free motion: no static state
        delta[sel] = _solve_each(c[sel], rhs[sel], basis)
    return delta


def _solve_each(c: np.ndarray, rhs: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """``solve_on_complement`` on a stack; when one matrix is singular (a curve's slope 0
    zeroes a mount's stiffness), design by design, nan for the singular ones (their points
    then go to the verification and the kernel's fallback, never through as values)."""
    try:
        return solve_on_complement(c, rhs, basis)
    except np.linalg.LinAlgError:
        out = np.full(rhs.shape, np.nan)
        for i in range(len(c)):
            try:
                out[i] = solve_on_complement(c[i : i + 1], rhs[i : i + 1], basis)[0]
            except np.linalg.LinAlgError:
                continue
        return out


def _secant_update(tables, choice, factor, compression, k_static) -> np.ndarray:
    """One secant step: curve mounts get F(d)/d on the load axis, the tangent ratio elsewhere."""
    return _curve_values(tables, choice, factor, compression, k_static)[0]


def _curve_values(
    tables: CandidateTables,
    choice: np.ndarray,
    factor: np.ndarray,
    compression: np.ndarray,
    k_static: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Secant and tangent stiffness (D, m, 6) of designs at their compressions (D, m) [m].

    Curve mounts: the translational axes are the catalogue values scaled by F'(d)/k_y; on the
    load axis the secant has F(d)/d (F'(d) at d ≤ 1e-12 m), the tangent F'(d). Other mounts
    keep ``k_static``.
    """
    slope, force, curved = _curve_slope_and_force(tables, choice, compression)
    slope, force = factor * slope, factor * force
    positive = compression > 1e-12
    ratio = np.where(positive, force / np.where(positive, compression, 1.0), slope)
    catalogue = per_mount(tables.k, choice)
    with np.errstate(invalid="ignore", divide="ignore"):  # the linear mounts' (unused) values
        axes = catalogue[..., :3] * (slope / catalogue[..., 1])[..., None]
    secant, tangent = k_static.copy(), k_static.copy()
    secant[..., :3] = np.where(curved[..., None], axes, k_static[..., :3])
    tangent[..., :3] = secant[..., :3]
    secant[..., 1] = np.where(curved, ratio, k_static[..., 1])
    tangent[..., 1] = np.where(curved, slope, k_static[..., 1])
    return secant, tangent


def _curve_slope_and_force(
    tables: CandidateTables, choice: np.ndarray, compression: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """F'(d) [N/m] and F(d) [N] of each curve mount at its compression (unscaled), (D, m),
    and which mounts carry a curve type (D, m); 0 at the other mounts (one vectorised pass,
    :class:`mountopt.batch.curvetable.CurveTable`, bit for bit the curves' own values)."""
    return tables.curve_table.evaluate(choice, compression)
