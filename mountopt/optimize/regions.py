"""Types and positions together, where mounts may move inside their regions.

The steps, each sound on its own:

1. **A bound valid over the regions.** Moving mount s by Δ_s changes its deformation by
   D_s δ = −R_s [Δ_s]× φ_body, so, with Ĉ = L⁻¹ C L⁻ᵀ (M = L Lᵀ), H_s = K_s^½ G_s L⁻ᵀ at the
   reference positions and E_s = K_s^½ D_s L⁻ᵀ,
   Ĉ(p) − Ĉ(p₀) = Σ_s (H_sᵀE_s + E_sᵀH_s + E_sᵀE_s), whose norm is at most
   ε = Σ_s (2‖H_s‖ e_s + e_s²), e_s = √(max k_s)·|Δ_s|max·‖S_rot L⁻ᵀ‖ (K_s the stiffest
   candidate of the mount). By Weyl's inequality every eigenvalue moves by at most ε, and by
   Loewner order it lies between its values at the softest and stiffest completion, so an
   assignment whose interval [λ_i(soft) − ε, λ_i(stiff) + ε] lies in a window (one per
   forcing range) for some i fails isolation at every position of the regions. Only such
   assignments are excluded; when all are, ``infeasible`` is proven over the regions.
2. **Sampled positions.** Every remaining assignment is screened (batched) at the written
   positions, the region centres and seeded random positions in the regions; a design
   feasible at one of them is a verified design.
3. **Positions by IPOPT**, best-first (by the best sampled objective), within a time budget:
   every constraint the NLP can express (frequency limit, load ratings, deflection, tilt,
   ``max_transmissibility``) is in it, and every answer is re-checked with the numpy kernel;
   one that fails the re-check is discarded and the sampled design kept.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .discrete import _objective, _stiffness_ranges, inside_a_window, isolation_windows
from .evaluate import LayoutEvaluator
from .space import DesignSpace

__all__ = ["RegionSearch", "region_slack", "search_regions"]

#: Seeded random position sets screened besides the written positions and the centres.
POSITION_SAMPLES = 16
#: Default wall-time budget of the IPOPT position searches [s].
POSITION_BUDGET = 60.0
#: IPOPT limits per assignment: a converging solve takes 15–40 iterations here; one that
#: wanders (no feasible point) is cut short instead of taking the whole budget.
IPOPT_OPTIONS = {"max_iter": 100, "max_cpu_time": 3.0}
#: Assignments screened per batched call.
BATCH = 4096


def region_slack(evaluator: LayoutEvaluator, space: DesignSpace) -> float:
    """ε: a bound on how far any eigenvalue of Ĉ can move over the regions [rad²/s²].

    Valid for every assignment of the space (K_s of the stiffest candidate, including the
    operating-stiffness range of force–deflection curves) and every position in the regions.
    """
    model = evaluator.model
    _, k_hi = _stiffness_ranges(evaluator)
    w_t = evaluator.layout.whiten.T  # L⁻ᵀ
    kept = list(model.kept)
    total = 0.0
    for s, choice in enumerate(space.mounts):
        if choice.region is None:
            continue
        p0 = evaluator.model.elements[evaluator.mount_elements[s]].position
        reach = np.maximum(np.abs(choice.region[0] - p0), np.abs(choice.region[1] - p0))
        delta = float(np.linalg.norm(reach))
        if delta == 0.0:
            continue
        k_max = k_hi[s, : len(choice.candidates), :3].max(axis=0)  # per local axis
        h = np.linalg.norm(np.sqrt(k_max)[:, None] * (evaluator.layout.jacobians[s, :3] @ w_t), 2)
        body = model.elements[evaluator.mount_elements[s]].first_body
        rot = [kept.index(6 * body + 3 + a) for a in range(3) if 6 * body + 3 + a in kept]
        s_rot = np.linalg.norm(w_t[rot], 2) if rot else 0.0
        e = np.sqrt(k_max.max()) * delta * s_rot
        total += 2.0 * h * e + e * e
    return float(total)


def _excluded(evaluator: LayoutEvaluator, choices: np.ndarray, eps: float) -> np.ndarray:
    """Assignments with a mode in the window at every position of the regions."""
    windows = isolation_windows(evaluator)
    if not len(windows):
        return np.zeros(len(choices), dtype=bool)
    k_lo, k_hi = _stiffness_ranges(evaluator)
    per_mount = evaluator.space.mount_indices(choices)
    rows = np.arange(per_mount.shape[1])
    lam_lo = np.linalg.eigvalsh(evaluator._stiffness(k_lo[rows, per_mount], whitened=True))
    lam_hi = np.linalg.eigvalsh(evaluator._stiffness(k_hi[rows, per_mount], whitened=True))
    return inside_a_window(lam_lo - eps, lam_hi + eps, windows)


@dataclass
class RegionSearch:
    """Outcome of :func:`search_regions`.

    Attributes
    ----------
    best : numpy.ndarray or None
        Per-group choice of the best verified design.
    positions : dict
        Its mount positions [m].
    objective : float
        Its objective (numpy evaluator at those positions).
    candidates : int
        Assignments not excluded by the bound valid over the regions.
    excluded : int
        Assignments excluded by it (proven infeasible at every position).
    sampled_feasible : int
        Assignments feasible at some sampled position set.
    position_searches : int
        Assignments whose positions IPOPT optimised.
    locally_optimal : bool
        The chosen design's positions are an IPOPT local optimum that passed the re-check.
    complete : bool
        Every candidate got an IPOPT search.
    rejected : int
        IPOPT answers discarded because the kernel re-check failed.
    notes : list of str
        What was assumed.
    """

    best: np.ndarray | None = None
    positions: dict = field(default_factory=dict)
    objective: float = np.inf
    candidates: int = 0
    excluded: int = 0
    sampled_feasible: int = 0
    position_searches: int = 0
    locally_optimal: bool = False
    complete: bool = False
    rejected: int = 0
    notes: list = field(default_factory=list)


def _position_sets(space: DesignSpace, seed: int) -> list[dict[str, np.ndarray]]:
    """Written (clipped), centre and seeded random positions of the mounts with regions."""
    rng = np.random.default_rng(seed)
    sets = []
    free = [m for m in space.mounts if m.region is not None]
    sets.append({m.name: np.clip(m.at, m.region[0], m.region[1]) for m in free})
    sets.append({m.name: 0.5 * (m.region[0] + m.region[1]) for m in free})
    for _ in range(POSITION_SAMPLES):
        sets.append({m.name: rng.uniform(m.region[0], m.region[1]) for m in free})
    return sets


def _all_choices(space: DesignSpace) -> np.ndarray:
    sizes = space.group_sizes
    index = np.arange(space.size)
    return np.stack(np.unravel_index(index, sizes), axis=1)


def _screen_at(
    space: DesignSpace, positions: dict, choices: np.ndarray, objective: str
) -> tuple[np.ndarray, np.ndarray]:
    """Feasibility (every constraint) and objective of assignments at one position set."""
    evaluator = LayoutEvaluator(space, positions)
    ok = np.zeros(len(choices), dtype=bool)
    values = np.full(len(choices), np.inf)
    for start in range(0, len(choices), BATCH):
        part = choices[start : start + BATCH]
        feasible = evaluator.screen(part).feasible
        if feasible.any():
            value, within = _objective(evaluator, part[feasible], objective)
            rows = start + np.flatnonzero(feasible)
            ok[rows] = within
            values[rows] = np.where(within, value, np.inf)
    return ok, values


def search_regions(
    space: DesignSpace,
    evaluator: LayoutEvaluator,
    objective: str,
    verify: Callable[[np.ndarray, dict], tuple[bool, float]],
    say: Callable[[str], None],
    budget: float | None = None,
    seed: int = 0,
) -> RegionSearch:
    """Choose types and positions together (module docstring).

    Parameters
    ----------
    space : DesignSpace
        With regions on some mounts.
    evaluator : LayoutEvaluator
        At the reference positions (written, clipped into the regions).
    objective : str
        The objective to minimise.
    verify : callable
        (choice, positions) → (all constraints met by the numpy kernel, objective).
    say : callable
        Progress messages.
    budget : float, optional
        Wall time for the IPOPT searches [s]; default :data:`POSITION_BUDGET`.
    seed : int
        Seed of the sampled positions.
    """
    out = RegionSearch()
    choices = _not_excluded(space, evaluator, out, say)
    if not len(choices):
        out.complete = True
        return out
    sets = _position_sets(space, seed)
    best_value, best_set = _sampled(space, sets, choices, objective, out, say)
    verified: list[tuple[float, int, dict, bool]] = []  # (objective, index, positions, local)
    for j in np.flatnonzero(np.isfinite(best_value)):
        ok, value = verify(choices[j], sets[best_set[j]])
        if ok:
            verified.append((value, int(j), sets[best_set[j]], False))
    if objective == "cost":  # cost does not depend on positions: cheapest first
        order = np.argsort([best_cost(space, c) for c in choices], kind="stable")
    else:  # sampled-feasible first, best sampled objective first
        order = np.argsort(best_value, kind="stable")
    ipopt = _ipopt_runner(space, evaluator, objective)
    limit = POSITION_BUDGET if budget is None else budget
    if ipopt is None:
        out.notes.append(
            "positions only sampled: the IPOPT position steps serve the transmissibility, "
            "floor_force and cost objectives over the running speeds, with linear mounts "
            "without force-deflection curves or frequency tables"
        )
        searched = 0
    else:
        starts = [sets[i] if i >= 0 else sets[0] for i in best_set]
        searched = _position_searches(
            space, choices, order, starts, ipopt, verify, verified, out, objective, limit, say
        )
    out.complete = ipopt is not None and searched == len(choices)
    if not out.complete and ipopt is not None:
        out.notes.append(
            f"positions searched by IPOPT for {searched} of {len(choices)} assignments within "
            f"the {limit:g} s budget (the others only at sampled positions)"
        )
    if verified:
        value, j, positions, local = min(verified, key=lambda v: (v[0], not v[3]))
        out.best, out.objective, out.positions = choices[j], value, positions
        out.locally_optimal = local
    return out


def _not_excluded(space, evaluator, out: RegionSearch, say) -> np.ndarray:
    """The assignments the bound valid over the regions does not exclude."""
    choices = _all_choices(space)
    eps = region_slack(evaluator, space)
    excluded = np.zeros(len(choices), dtype=bool)
    for start in range(0, len(choices), BATCH):
        excluded[start : start + BATCH] = _excluded(evaluator, choices[start : start + BATCH], eps)
    out.excluded = int(excluded.sum())
    choices = choices[~excluded]
    out.candidates = len(choices)
    say(
        f"regions: {out.excluded} assignments fail isolation at every position of the regions "
        f"(eigenvalue bound ε = {eps:.4g} rad²/s²), {out.candidates} remain"
    )
    return choices


def _sampled(space, sets, choices, objective, out: RegionSearch, say):
    """Per assignment, the best objective over the sampled position sets and which set."""
    best_value = np.full(len(choices), np.inf)
    best_set = np.full(len(choices), -1)
    for i, positions in enumerate(sets):
        ok, values = _screen_at(space, positions, choices, objective)
        better = ok & (values < best_value)
        best_value[better] = values[better]
        best_set[better] = i
    out.sampled_feasible = int(np.isfinite(best_value).sum())
    say(
        f"regions: {out.sampled_feasible} of {out.candidates} assignments feasible at one of "
        f"{len(sets)} sampled position sets"
    )
    return best_value, best_set


def _position_searches(
    space, choices, order, starts, ipopt, verify, verified, out, objective, limit, say
) -> int:
    """IPOPT position searches in ``order`` within ``limit`` seconds; every answer the kernel
    accepts goes to ``verified``. Returns the number of assignments searched."""
    clock = time.perf_counter()
    searched = 0
    for j in order:
        if time.perf_counter() - clock > limit:
            break
        cost = best_cost(space, choices[j]) if objective == "cost" else None
        if cost is not None and verified and min(verified)[0] <= cost:
            searched += 1  # cost does not depend on positions: nothing to gain
            continue
        result = ipopt(choices[j], starts[j])
        searched += 1
        out.position_searches += 1
        if result is None:
            continue
        positions, status = result
        ok, value = verify(choices[j], positions)
        if not ok:
            out.rejected += 1
            continue
        verified.append((value, int(j), positions, status == "optimal"))
        say(
            f"positions for {[t.name for t in space.types_of(choices[j]).values()]}: "
            f"{status}, {objective} = {value:.4g}"
        )
    return searched


def best_cost(space: DesignSpace, choice: np.ndarray) -> float:
    """Price of one assignment (independent of positions)."""
    return float(sum(t.price for t in space.types_of(choice).values()))


def _ipopt_runner(space: DesignSpace, evaluator: LayoutEvaluator, objective: str):
    """A function (choice, start positions) → (positions, status) or None; None if IPOPT
    cannot serve this problem."""
    study = evaluator.study
    if study.beyond_constant_forces or objective == "floor_force":  # every running case
        from .joint import region_runner

        return region_runner(space, evaluator, objective)
    if objective not in ("transmissibility", "cost") or study.speed_range_hz is None:
        return None
    if not study.excitations or evaluator._curves or evaluator.has_tables:
        return None
    try:
        from .positions import optimise_positions
    except ImportError:
        return None
    problem = space.problem
    design = problem.design
    model = study.model
    free = list(evaluator.mount_elements)
    regions = [m.region for m in space.mounts]
    speed = study.speed_range_hz
    omega_max = 2 * np.pi * speed[0] / study.isolation_ratio

    def run(choice: np.ndarray, start: dict) -> tuple[dict, str] | None:
        types = space.types_of(choice)
        stiffness = np.array([types[m.name].stiffness for m in space.mounts])
        damping = np.array([types[m.name].damping for m in space.mounts])
        # IPOPT meets constraints to its tolerance (≈1e-8 relative): aim a hair inside.
        ranges = [
            None
            if (r := types[m.name].load_range) is None
            else (r[0] + 1e-6 * (r[1] - r[0]), r[1] - 1e-6 * (r[1] - r[0]))
            for m in space.mounts
        ]
        first = np.array([start.get(m.name, m.at) for m in space.mounts])
        try:
            outcome = optimise_positions(
                model,
                free,
                regions,
                stiffness,
                damping,
                list(study.excitations),
                speed,
                omega_max,
                load_ranges=ranges,
                max_static_deflection=None
                if design.max_static_deflection is None
                else design.max_static_deflection * (1 - 1e-6),
                start=first,
                max_tilt=None if design.max_tilt is None else design.max_tilt * (1 - 1e-6),
                tilt_rows=evaluator.layout.tilt_rows,
                max_ratio=design.max_transmissibility,
                ipopt_options=IPOPT_OPTIONS,
            )
        except ValueError:
            return None
        if outcome.status not in ("optimal", "feasible"):
            return None
        # IPOPT honours bounds to its tolerance: clip into the regions (the clipped design is
        # what the kernel then verifies).
        moved = {
            m.name: outcome.positions[i]
            if m.region is None
            else np.clip(outcome.positions[i], m.region[0], m.region[1])
            for i, m in enumerate(space.mounts)
        }
        return moved, outcome.status

    return run
