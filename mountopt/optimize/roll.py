"""``solve`` with a roll-decoupling objective: ``focalisation`` or ``roll_decoupling``.

The free mount angles (``tilt`` min/max) and positions (``region``) are chosen by
:func:`mountopt.symbolic.focal.decouple_roll` for the catalogue types as written; the answer is
re-analysed by the numpy kernel and returned as a :class:`SolveResult`. The objective does not
read the excitations, so it applies to problems whose excitations ``solve``'s floor-force
objectives do not model (unbalance, torque, several ranges); the isolation rule of every range
and order is checked on the answer.
"""

from __future__ import annotations

import numpy as np

__all__ = ["solve_roll"]

KINDS = {"focalisation": "focal", "roll_decoupling": "roll"}


def solve_roll(problem, say):
    """Solve a problem whose ``design.objective`` is ``focalisation`` or ``roll_decoupling``.

    Returns
    -------
    SolveResult
        Status ``feasible`` when the kernel's re-analysis meets every constraint (a local
        optimum of a non-convex program, said so in the message; never ``optimal``); else
        ``infeasible`` with the reason and the caveat that a local search proves nothing.
    """
    from ..analysis import analyze_study, build_study
    from ..symbolic.focal import decouple_roll
    from .solve import Infeasibility, MountDesign, SolveResult, _checked, _margins

    objective = problem.design.objective
    kind = KINDS[objective]
    as_written = analyze_study(build_study(problem))
    result = decouple_roll(problem, kind)
    say(f"roll decoupling ({kind}): {result.message}, {result.iterations} iterations")
    positions = {k: np.array(v) for k, v in result.positions_m.items()}
    study = build_study(problem, positions=positions, angles=result.angles_rad)
    checked = analyze_study(study)
    ok = result.status == "locally optimal" and _checked(checked, problem)
    mounts = tuple(
        MountDesign(
            m.name,
            r.type or m.name,
            tuple(float(v) for v in result.positions_m.get(m.name, m.at)),
            r.static_load_n,
            r.load_range_n,
            result.angles_rad.get(m.name, None if m.tilt is None else m.tilt.design_angle),
        )
        for m, r in zip(problem.mounts, checked.mounts, strict=True)
    )
    search = {
        "method": f"IPOPT on the CasADi model ({kind}), several starts, kernel re-check",
        "iterations": result.iterations,
        "seconds": result.seconds,
        "coupling_as_written": result.coupling_start,
        "proven": False,
        "assumed": [
            "angles and positions: a local search (IPOPT from several starts); types as written"
        ],
    }
    if ok:
        message = (
            f"{objective}: coupling {result.coupling:.3g} (design as written "
            f"{result.coupling_start:.3g}); locally optimal angles and positions, not proven "
            "global; types as written"
        )
        return SolveResult(
            "feasible",
            result.coupling,
            objective,
            result.coupling_start,
            _checked(as_written, problem),
            mounts,
            checked.modes,
            checked.isolation,
            _margins(checked, problem),
            search,
            None,
            message,
        )
    reason = Infeasibility(
        "isolation" if checked.isolation.ok is False else "roll decoupling",
        f"no design found by the local search ({result.message}); not a proof that none exists",
        float("nan"),
        ("widen the tilt range", "give the mounts regions", "choose other mount types"),
    )
    return SolveResult(
        "infeasible",
        None,
        objective,
        result.coupling_start,
        _checked(as_written, problem),
        (),
        (),
        checked.isolation,
        {},
        search,
        reason,
        reason.message,
    )
