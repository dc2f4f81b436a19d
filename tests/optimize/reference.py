"""Independent reference for the solve tests: every design analysed one at a time.

Nothing here imports ``mountopt.optimize`` beyond ``design_space`` (to list the assignments):
each design is built as a study and analysed by the numpy kernel (``analyze_study``: modes by
``scipy.linalg.eigh``, static state, levelling, decoupling, the DESIGN §5 floor-force ratio),
and the point and floor responses are solved per design with the kernel's direct solve at the
operating point. The search's batched evaluator (``optimize/evaluate.py``), its bounds and its
symmetry reduction share none of this code.
"""

from __future__ import annotations

import itertools

import numpy as np

from mountopt.analysis import analyze_study, build_study
from mountopt.analysis.statics import static_summary
from mountopt.dynamics import assemble, floor_response, mount_phase_lags, response_direct
from mountopt.optimize import design_space

SPEEDS = 101  # DESIGN §5 grid


def _floor_grid(study, case) -> np.ndarray:
    if case.spectrum is not None:
        lo, hi = case.spectrum[0][0], case.spectrum[0][-1]
    else:
        lo, hi = study.frequency_hz[0], study.frequency_hz[-1]
    grid = np.linspace(lo, hi, SPEEDS)
    return grid[grid > 0] if case.quantity != "displacement" else grid


def evaluate(problem, types, positions=None, scale=None) -> dict:
    """Every objective and constraint value of one design, by the kernel.

    Parameters
    ----------
    problem : Problem
    types : dict
        Mount name → ResolvedMountType.
    positions : dict, optional
        Mount name → position [m].
    scale : dict, optional
        Mount name → stiffness factor (applied to stiffness and force curve).
    """
    if scale:
        from dataclasses import replace

        types = {
            name: replace(
                t,
                stiffness=tuple(scale.get(name, 1.0) * k for k in t.stiffness),
                rotational_stiffness=tuple(
                    scale.get(name, 1.0) * k for k in t.rotational_stiffness
                ),
                force_deflection=None
                if t.force_deflection is None
                else tuple((d, scale.get(name, 1.0) * f) for d, f in t.force_deflection),
            )
            for name, t in types.items()
        }
    study = build_study(problem, types=types, positions=positions)
    result = analyze_study(study)
    design = problem.design
    out = {
        "isolation": bool(result.isolation.ok is not False),
        "loads": np.array([m.static_load_n for m in result.mounts]),
        "ranges": [m.load_range_n for m in result.mounts],
        "compression": max(m.static_deflection_m for m in result.mounts),
        "tilt": result.levelling.tilt_rad,
        "transmissibility": result.transmissibility,
        "decoupling": None if result.decoupling is None else result.decoupling.worst_decoupling,
        "cost": sum(t.price for t in types.values())
        if all(t.price is not None for t in types.values())
        else None,
        "frequency_hz": np.array([m.frequency_hz for m in result.modes]),
    }
    model = static_summary(study).model
    matrices = assemble(model)
    out["displacement"] = None
    if design.point is not None:
        body = [b.name for b in model.bodies].index(design.point_body)
        jac = model.point_jacobian(body, np.asarray(design.point, float))
        if study.speed_range_hz is not None and study.excitations:
            omega = 2 * np.pi * np.linspace(*study.speed_range_hz, SPEEDS)
            worst = 0.0
            for e in study.excitations:
                delta = response_direct(matrices, model.point_load(e.body, e.point, e.force), omega)
                worst = max(worst, float(np.linalg.norm(delta @ jac.T, axis=1).max()))
            out["displacement"] = worst
        motion, ratio = 0.0, 0.0
        for case in study.floor_excitations:
            freq = _floor_grid(study, case)
            delays = mount_phase_lags(model, case.wave_direction, case.wave_speed)
            delta = floor_response(model, matrices, case.direction, 2 * np.pi * freq, delays)
            u = np.linalg.norm(delta @ jac.T, axis=1)
            ratio = max(ratio, float(u.max()))
            floor = case.displacement(freq)
            motion = max(motion, float(np.where(np.isfinite(floor), u * floor, 0.0).max()))
        out["floor_motion"] = motion if study.floor_excitations else None
        out["floor_transmissibility"] = ratio if study.floor_excitations else None
    checks = {"isolation": out["isolation"]}
    checks["load range"] = all(
        r is None or r[0] <= load <= r[1]
        for load, r in zip(out["loads"], out["ranges"], strict=True)
    )
    if design.max_static_deflection is not None:
        checks["static deflection"] = out["compression"] <= design.max_static_deflection
    if design.max_tilt is not None and out["tilt"] is not None:
        checks["tilt"] = out["tilt"] <= design.max_tilt
    if design.min_decoupling is not None:
        checks["decoupling"] = out["decoupling"] >= design.min_decoupling
    if design.max_transmissibility is not None:
        checks["transmissibility"] = out["transmissibility"] <= design.max_transmissibility
    if design.max_displacement is not None:
        checks["displacement"] = out["displacement"] <= design.max_displacement
    if design.max_floor_motion is not None:
        checks["floor motion"] = out["floor_motion"] <= design.max_floor_motion
    out["checks"] = checks
    out["feasible"] = all(checks.values())
    return out


def enumerate_designs(problem, positions=None):
    """(mount name → type name, values) of every type assignment of the problem."""
    space = design_space(problem)
    for choice in itertools.product(*(range(n) for n in space.group_sizes)):
        types = space.types_of(np.array(choice))
        yield {k: t.name for k, t in types.items()}, evaluate(problem, types, positions)


def best_design(problem, objective=None, positions=None):
    """(value, design) of the best feasible design by enumeration ((inf, None) if none)."""
    objective = objective or problem.design.objective
    best = (np.inf, None)
    for design, values in enumerate_designs(problem, positions):
        if values["feasible"] and values[objective] < best[0]:
            best = (values[objective], design)
    return best


def optimal_designs(problem, rel=1e-9, objective=None, positions=None):
    """(value, designs) of every feasible design within ``rel`` of the best, by enumeration.

    Mirror images of a design tie exactly in exact arithmetic, yet their computed objectives can
    differ by an ulp, so which tied design is "the" optimum depends on rounding: a test compares a
    search's design with this set, not with one arbitrary member of it.
    """
    objective = objective or problem.design.objective
    rows = [
        (values[objective], design)
        for design, values in enumerate_designs(problem, positions)
        if values["feasible"]
    ]
    if not rows:
        return np.inf, []
    best = min(value for value, _ in rows)
    return best, [design for value, design in rows if value <= best * (1 + rel)]
