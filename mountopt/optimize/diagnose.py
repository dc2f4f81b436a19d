"""Why no design meets the constraints, by how much, and what to relax.

Every amount is exact over the design space: for each blocking constraint, the best value any
design reaches while every other constraint holds (:func:`mountopt.optimize.discrete._diagnose`,
computed by the same search with the same bounds), which is the relaxation that makes the
problem feasible. Isolation failures name the modes no mount choice can move: by Loewner order
mode i lies between its value at the softest and at the stiffest assignment, and a mode whose
whole interval sits in the window, with its strain energy in the joints, is a mode of the
machine's own structure.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .closest import BLOCKING
from .discrete import DiscreteResult, _stiffness_ranges
from .evaluate import LayoutEvaluator
from .space import DesignSpace

__all__ = ["Infeasibility", "explain"]


@dataclass(frozen=True)
class Infeasibility:
    """Why no design meets the constraints, and what to relax.

    Attributes
    ----------
    constraint : str
        The constraint that cannot be met (``isolation``, ``load range``, ``static
        deflection``, ``tilt``, ``decoupling``, ``max_transmissibility``, ...).
    message : str
        What is needed and what the best design reaches, e.g. "isolation needs ...".
    shortfall : float
        By how much, in the unit named in the message.
    relax : tuple of str
        Changes that would make the problem feasible or closer to it.
    """

    constraint: str
    message: str
    shortfall: float
    relax: tuple[str, ...]


def _load_text(space: DesignSpace, choice: np.ndarray, row: dict) -> tuple[str, float]:
    """The mount furthest outside its load rating in one design."""
    per_mount = space.mount_indices(choice)
    worst, text = 0.0, ""
    for s, (m, t) in enumerate(zip(space.mounts, per_mount, strict=True)):
        rng = m.candidates[t].load_range
        if rng is None:
            continue
        load = row["load"][s]
        short = max(rng[0] - load, load - rng[1], 0.0)
        if short > worst:
            worst = short
            text = (
                f"mount {m.name} carries {load:.0f} N, outside the rating "
                f"[{rng[0]:.0f}, {rng[1]:.0f}] N of {m.candidates[t].name}"
            )
    return text, worst


def _window_text(evaluator: LayoutEvaluator, row: dict) -> str:
    parts = []
    for lo, hi in evaluator.isolation_windows:  # every forcing range's window
        inside = [f for f in row["frequency_hz"] if lo <= f <= hi]
        if inside:
            parts.append(
                ", ".join(f"{f:.2f}" for f in inside) + f" Hz inside [{lo:.2f}, {hi:.2f}] Hz"
            )
    return "; ".join(parts) or "no natural frequency inside a window"


def _ranges_explanation(space: DesignSpace, evaluator: LayoutEvaluator, search) -> Infeasibility:
    """Isolation fails in every design, with several forcing ranges (operations × orders).

    With the diagnosis's exact reach (``search.blocking["isolation"]``: the largest ratio any
    design meeting every other constraint reaches, over every window) the message names that
    design and the shortfall is required − reach; otherwise the shortfall is unknown (nan).
    """
    windows = ", ".join(
        f"{f.operation} × {f.order:g} [{lo:.2f}, {hi:.2f}] Hz"
        for f, (lo, hi) in zip(evaluator.forcing_ranges, evaluator.isolation_windows, strict=True)
    )
    near = search.closest_rated or search.closest
    detail = "" if near is None else f"; the nearest design has {_window_text(evaluator, near[1])}"
    relax = ["relax isolation_ratio"]
    shortfall = float("nan")
    if "isolation" in search.blocking:
        required = evaluator.study.isolation_ratio
        value, choice = search.blocking["isolation"]
        names = ", ".join(f"{m}: {t.name}" for m, t in space.types_of(choice).items())
        text, relax[0] = _describe("isolation", required, value, names)
        detail += f"; {text}"
        shortfall = float(required - value)
    return Infeasibility(
        "isolation",
        "no type assignment keeps every natural frequency outside the windows of every "
        f"operating range and order ({windows})" + detail,
        shortfall,
        (
            *relax,
            "offer softer or stiffer types",
            "drop an order from an operation's orders where it does not act",
        ),
    )


def explain(
    space: DesignSpace,
    evaluator: LayoutEvaluator,
    search: DiscreteResult,
    robust: float | None = None,
    nominal: DiscreteResult | None = None,
    share: float | None = None,
) -> Infeasibility:
    """Name the constraint that cannot be met, by how much, and what to relax.

    Parameters
    ----------
    space, evaluator : DesignSpace, LayoutEvaluator
        The problem at the positions searched.
    search : DiscreteResult
        A search run with ``diagnose=True`` (``blocking`` filled).
    robust : float, optional
        The stiffness tolerance, when the robust search found nothing.
    nominal : DiscreteResult, optional
        With ``robust``: the search at nominal stiffness.
    share : float, optional
        With ``robust``: the yield of the nominal optimum [-].
    """
    if robust and nominal is not None and nominal.best is not None:
        names = ", ".join(t.name for t in space.types_of(nominal.best).values())
        meet = "design meets" if nominal.feasible == 1 else "designs meet"
        return Infeasibility(
            "robustness",
            f"{nominal.feasible} {meet} every constraint at nominal stiffness, but "
            f"none for every mount stiffness within ±{100 * robust:.0f} %; the nominal "
            f"optimum ({names}) stays feasible for {100 * (share or 0.0):.1f} % of sampled "
            "mount sets and corners",
            float(1.0 - (share or 0.0)),
            (
                f"accept a smaller tolerance than ±{100 * robust:.0f} %",
                "offer types between the chosen ones (finer stiffness steps)",
                "lower isolation_ratio or widen the load ratings",
            ),
        )
    counts = search.counts
    if counts["isolation"] == 0:
        return _isolation_explanation(space, evaluator, search)
    if counts["load range"] == 0:
        choice, row, _ = search.closest_isolated
        text, worst = _load_text(space, choice, row)
        return Infeasibility(
            "load range",
            f"no type assignment keeps every mount inside its load rating; the isolated design "
            f"nearest its ratings: {text} (by {worst:.0f} N)",
            float(worst),
            (
                "offer types with a higher load rating (more elements in parallel) for the "
                "heavily loaded mounts",
                "move mounts towards the centre of gravity (regions)",
            ),
        )
    blocking = _blocking_explanation(space, evaluator, search)
    if counts["both"] == 0:
        choice_i, row_i, _ = search.closest_isolated
        choice_r, row_r, _ = search.closest_rated
        text, worst = _load_text(space, choice_i, row_i)
        names_i = ", ".join(t.name for t in space.types_of(choice_i).values())
        names_r = ", ".join(t.name for t in space.types_of(choice_r).values())
        return Infeasibility(
            "isolation and load range",
            f"isolation and the load ratings cannot be met together: "
            f"{_designs(counts['isolation'], 'isolated')} "
            f"{'overloads' if counts['isolation'] == 1 else 'overload'} a mount"
            f" (nearest: {names_i}; {text}, by {worst:.0f} N); "
            f"{_designs(counts['load range'], 'within the ratings')}"
            f" {'has' if counts['load range'] == 1 else 'have'} natural frequencies in the window"
            f" (nearest: {names_r}; "
            f"{_window_text(evaluator, row_r)})",
            float(worst),
            (
                *(() if blocking is None else blocking.relax),
                "offer softer types with higher load ratings",
                "lower isolation_ratio or raise the lowest running speed",
                "move the mounts (regions) to shift the rocking modes and the load split",
            ),
        )
    if blocking is not None:
        return blocking
    return Infeasibility(
        "combination",
        "no type assignment meets all constraints together, and relaxing any one of them "
        "alone does not help: at least two must change (isolation, load ratings, static "
        "limits, decoupling and response bounds)",
        float("nan"),
        ("relax two of the limits in [design] together", "offer more candidate types"),
    )


def _limits(space: DesignSpace, evaluator: LayoutEvaluator) -> dict[str, float | None]:
    design = space.problem.design
    return {
        "isolation": evaluator.study.isolation_ratio,
        "load range": 0.0,
        "static deflection": design.max_static_deflection,
        "tilt": design.max_tilt,
        "decoupling": design.min_decoupling,
        "max_transmissibility": design.max_transmissibility,
        "max_displacement": design.max_displacement,
        "max_floor_motion": design.max_floor_motion,
    }


def _describe(key: str, limit: float, value: float, names: str) -> tuple[str, str]:
    """(what the best design reaches, the relaxation) of one blocking constraint."""
    best = f"the best design meeting every other constraint ({names})"
    if key == "isolation":
        return (
            f"isolation_ratio = {limit:.4g} cannot be met: {best} reaches a ratio of {value:.4g}",
            f"accept isolation_ratio below {value:.4g}"
            if value > 1
            else "no isolation ratio above 1 is reachable together with the other limits",
        )
    if key == "load range":
        return (
            f"the load ratings cannot be met: {best} leaves a rating by {value:.0f} N",
            f"widen that load rating by {value:.0f} N (or offer types rated for it)",
        )
    if key == "static deflection":
        return (
            f"max_static_deflection = {1e3 * limit:.2f} mm cannot be met: {best} "
            f"compresses {1e3 * value:.2f} mm",
            f"raise max_static_deflection to {1e3 * value:.2f} mm",
        )
    if key == "tilt":
        return (
            f"max_tilt = {limit:.3g} rad cannot be met: {best} tilts {value:.3g} rad",
            f"raise max_tilt to {value:.3g} rad (or level with shims)",
        )
    if key == "decoupling":
        return (
            f"min_decoupling = {limit:.3g} cannot be met: {best} reaches {value:.3g}",
            f"lower min_decoupling to {value:.3g}",
        )
    return (
        f"{key} = {limit:.4g} cannot be met: {best} reaches {value:.4g}",
        f"raise {key} to {value:.4g}",
    )


def _blocking_explanation(space, evaluator, search) -> Infeasibility | None:
    """Exact relaxations: each constraint alone, with every other one holding."""
    limits = _limits(space, evaluator)
    items = []
    for key, (value, choice) in search.blocking.items():
        limit = limits[key]
        if limit is None:
            continue
        names = ", ".join(f"{m}: {t.name}" for m, t in space.types_of(choice).items())
        text, relax = _describe(key, limit, value, names)
        larger = BLOCKING[key]
        shortfall = (limit - value) if larger else (value - limit)
        scale = abs(limit) if limit else 1.0
        # The limits a user adds in [design] first (the problem is feasible without them),
        # then the isolation rule and the load ratings; each by its relative change.
        always = key in ("isolation", "load range")
        items.append(((always, shortfall / scale), key, text, relax, shortfall))
    if not items:
        return None
    items.sort(key=lambda item: item[0])
    _, key, text, _, shortfall = items[0]
    message = "; ".join(t for _, _, t, _, _ in items)
    if len(items) > 1:
        message = "relaxing any one of these constraints alone makes the problem feasible: " + (
            message
        )
    return Infeasibility(key, message, float(shortfall), tuple(r for _, _, _, r, _ in items))


def _certified_softest(space: DesignSpace, evaluator: LayoutEvaluator) -> str:
    """An SDP lower bound on the highest suspension mode over every assignment, as text."""
    if evaluator._curves or evaluator.has_tables:
        return ""  # operating stiffness depends on the load split or the frequency
    try:
        from .convex import softest_reachable_frequency

        candidates = [np.array([c.stiffness for c in m.candidates]) for m in space.mounts]
        bound = softest_reachable_frequency(evaluator.model, evaluator.mount_elements, candidates)
    except (ImportError, ValueError):
        return ""
    return (
        f" (certified by a semidefinite bound: no assignment of these types, not even a "
        f"continuous blend, brings the highest suspension mode below {bound:.2f} Hz)"
    )


def _extreme_assignments(space, evaluator) -> tuple[np.ndarray, np.ndarray]:
    """Per-mount local stiffness of the softest and the stiffest completion, (m, 6) each."""
    k_lo, k_hi = _stiffness_ranges(evaluator)
    m = len(space.mounts)
    sizes = [len(space.mounts[s].candidates) for s in range(m)]
    softest = np.array([k_lo[s, : sizes[s]].min(axis=0) for s in range(m)])
    stiffest = np.array([k_hi[s, : sizes[s]].max(axis=0) for s in range(m)])
    return softest, stiffest


def _internal_modes(space, evaluator, window_hz) -> list[str]:
    """Modes in the window for every assignment whose strain energy is mostly in the joints."""
    model = evaluator.model
    softest, stiffest = _extreme_assignments(space, evaluator)
    lam_soft, shapes = scipy.linalg.eigh(
        evaluator._stiffness(softest[None], whitened=False)[0], evaluator.mass
    )
    lam_stiff = np.linalg.eigvalsh(evaluator._stiffness(stiffest[None], whitened=True)[0])
    f_soft = np.sqrt(np.clip(lam_soft, 0, None)) / (2 * np.pi)
    f_stiff = np.sqrt(np.clip(lam_stiff, 0, None)) / (2 * np.pi)
    lo, hi = window_hz
    jac = model.element_jacobians
    mounts = evaluator.mount_elements
    names = [b.name for b in model.bodies]
    body_of = model.kept // 6
    out = []
    for i in np.flatnonzero((f_soft >= lo) & (f_stiff <= hi)):
        phi = shapes[:, i]
        strain = {}
        for s, element in enumerate(model.elements):
            k6 = softest[mounts.index(s)] if s in mounts else element.stiffness6
            strain[element.name] = float(np.sum(k6 * (jac[s] @ phi) ** 2))
        total = sum(strain.values()) or 1.0
        in_mounts = sum(strain[model.elements[s].name] for s in mounts) / total
        if in_mounts >= 0.5:
            continue
        joints = [
            n
            for n, e in sorted(strain.items(), key=lambda x: -x[1])
            if e / total >= 0.05 and n not in {model.elements[s].name for s in mounts}
        ]
        kinetic = phi * (evaluator.mass @ phi)
        moving = [names[b] for b in range(len(names)) if kinetic[body_of == b].sum() >= 0.05]
        out.append(
            f"mode {i + 1} at {f_soft[i]:.2f} Hz (between {f_soft[i]:.2f} and "
            f"{f_stiff[i]:.2f} Hz for every assignment) is an internal mode of "
            f"{', '.join(moving)}: {100 * (1 - in_mounts):.0f} % of its strain energy is in the "
            f"joints {', '.join(joints)}, {100 * in_mounts:.0f} % in the mounts"
        )
    return out


def _isolation_explanation(space, evaluator, search) -> Infeasibility:
    study = evaluator.study
    if study.speed_range_hz is None:
        return _ranges_explanation(space, evaluator, search)
    lo_speed, hi_speed = study.speed_range_hz
    required = study.isolation_ratio
    f_lo, f_hi = lo_speed / required, hi_speed * required
    internal = _internal_modes(space, evaluator, (f_lo, f_hi))
    if internal:
        return Infeasibility(
            "isolation",
            f"isolation needs every natural frequency outside [{f_lo:.2f}, {f_hi:.2f}] Hz; "
            + "; ".join(internal)
            + ". No mount choice can move it out of the window",
            float("nan"),
            (
                "change the machine's structure (the joints named) to move the internal mode",
                "change the running speed range or the isolation_ratio",
            ),
        )
    # The softest assignment (each mount its softest candidate, Loewner-minimal) bounds how
    # low the suspension modes can go.
    softest, _ = _extreme_assignments(space, evaluator)
    lam = np.linalg.eigvalsh(evaluator._stiffness(softest[None], whitened=True))[0]
    freq = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    inside = freq[(freq >= f_lo) & (freq <= f_hi)]
    if inside.size:
        ratio = lo_speed / inside.max()
        return Infeasibility(
            "isolation",
            f"isolation needs every suspension mode ≤ {f_lo:.2f} Hz (running speeds from "
            f"{lo_speed:g} Hz, ratio {required:.4g}); even the softest assignment has modes at "
            + ", ".join(f"{f:.2f}" for f in inside)
            + " Hz"
            + _certified_softest(space, evaluator),
            float(inside.max() - f_lo),
            (
                f"run the machine from {inside.max() * required:.2f} Hz upwards",
                f"accept isolation_ratio = {ratio:.3f}"
                if ratio > 1
                else "no ratio above 1 is reachable with these types",
                "offer softer types, or move the mounts (regions) to lower the rocking modes",
            ),
        )
    near = search.closest_rated or search.closest
    detail = "" if near is None else f"; the nearest design has {_window_text(evaluator, near[1])}"
    return Infeasibility(
        "isolation",
        f"no type assignment keeps every natural frequency outside [{f_lo:.2f}, {f_hi:.2f}] Hz"
        + detail,
        float("nan"),
        ("relax isolation_ratio", "offer softer or stiffer types", "move the mounts (regions)"),
    )


def _designs(n: int, what: str) -> str:
    """``the 1 isolated design``, ``the 3 isolated designs`` (mirror images counted once)."""
    if what.startswith("within"):
        return f"the {n} design{'' if n == 1 else 's'} {what}"
    return f"the {n} {what} design{'' if n == 1 else 's'}"
