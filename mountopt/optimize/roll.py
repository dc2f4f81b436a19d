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
        optimum of a non-convex program, said so in the message; never ``optimal``). When
        the search finds no such design but the design as written meets every constraint
        (the search keeps every mode below the lowest window, which the isolation rule does
        not require), the design as written, ``feasible``, with that assumption listed. Else
        ``infeasible`` with the reason and the caveat that a local search proves nothing.
    """
    from ..analysis import analyze_study, build_study
    from ..symbolic.focal import decouple_roll
    from .solve import Infeasibility, SolveResult, _checked, _margins

    objective = problem.design.objective
    kind = KINDS[objective]
    as_written = analyze_study(build_study(problem))
    result = decouple_roll(problem, kind)
    say(f"roll decoupling ({kind}): {result.message}, {result.iterations} iterations")
    positions = {k: np.array(v) for k, v in result.positions_m.items()}
    study = build_study(problem, positions=positions, angles=result.angles_rad)
    checked = analyze_study(study)
    ok = result.status == "locally optimal" and _checked(checked, problem)
    mounts = _mount_designs(problem, checked, result.positions_m, result.angles_rad)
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
    if _checked(as_written, problem):
        return _written_design(problem, as_written, result, search)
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
        False,  # the design as written failed the check above
        (),
        (),
        checked.isolation,
        {},
        search,
        reason,
        reason.message,
    )


def _mount_designs(problem, analysis, positions: dict, angles: dict) -> tuple:
    """Per mount its :class:`MountDesign`: the analysed loads, the program's position and
    angle [m, rad] where it chose one, else the mount's ``at`` and design angle."""
    from .solve import MountDesign

    return tuple(
        MountDesign(
            m.name,
            r.type or m.name,
            tuple(float(v) for v in positions.get(m.name, m.at)),
            r.static_load_n,
            r.load_range_n,
            angles.get(m.name, None if m.tilt is None else m.tilt.design_angle),
        )
        for m, r in zip(problem.mounts, analysis.mounts, strict=True)
    )


def _written_design(problem, as_written, result, search: dict):
    """The design as written, ``feasible``: the search found no design with every mode below
    the lowest window, but the written one meets the isolation rule and every limit (the
    kernel's verdict), so ``infeasible`` would be false."""
    from .solve import SolveResult, _margins

    objective = problem.design.objective
    assumed = (
        "the local search keeps every mode below the lowest isolation window (sufficient for "
        "the isolation rule, not necessary) and found no such design: the design as written "
        "is returned"
    )
    message = (
        f"{objective}: coupling {result.coupling_start:.3g}, the design as written, which meets "
        f"every constraint; the local search found no design with every mode below the lowest "
        f"isolation window ({result.message}); not proven optimal; types as written"
    )
    return SolveResult(
        "feasible",
        result.coupling_start,
        objective,
        result.coupling_start,
        True,
        _mount_designs(problem, as_written, {}, {}),
        as_written.modes,
        as_written.isolation,
        _margins(as_written, problem),
        {**search, "assumed": [*search["assumed"], assumed]},
        None,
        message,
    )
