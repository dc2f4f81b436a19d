"""``batch/tolerance.robust_screen`` with a ``min_decoupling`` limit, against the kernel at the
tolerance vertices (issue 19, mutation testing).

No selected test had a decoupling limit under a stiffness tolerance, so combining the robust
decoupling flags with ``|`` instead of ``&`` survived: every nominally feasible design then
passed the robust decoupling check. The contract (the module docstring): decoupling is held
at **every vertex** of the box ±TOL, all 2⁴ = 16 of them for four mounts, and only a design
feasible at nominal stiffness can be robustly feasible (the returned flags of any other
design are its nominal ones).

The reference is the numpy kernel, one design and one vertex at a time: the problem's mounts
perturbed by ``Problem.with_stiffness_scale`` (the documented way the tolerance perturbs a
mount), built with the design's types and analysed by ``analyze_study``, whose
``design_checks`` read ``min_decoupling`` (machine-level kinetic-energy share, DESIGN §8),
the load ratings and the isolation rule. No code of the batched engine.

The box (x0 = 0.17, z0 = −0.06 m) has no mirror symmetry, so non-uniform factors change its
mode shapes (a uniform factor would not: K scales, the shapes stay). At ``min_decoupling`` =
0.6 and TOL = 0.1 (found by a scan of the 81 designs), 23 designs are feasible at nominal; 17
of them keep the limit at every vertex and 6 meet it at nominal but lose it at a vertex, 4 of
these while holding every other limit at every vertex, so the decoupling flag alone decides
their robust verdict. The ``|`` mutant passes all 6 (design (0, 1, 0, 1) is the first).
"""

from __future__ import annotations

import functools
import itertools

import numpy as np

from mountopt.analysis import analyze_study, build_study
from mountopt.batch import BatchEvaluator
from mountopt.batch.tolerance import robust_screen
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem, catalog

MIN_DECOUPLING = 0.6
TOL = 0.1
CHOICES = np.array(list(itertools.product(range(3), repeat=4)))
VERTICES = np.array(list(itertools.product([1.0 - TOL, 1.0 + TOL], repeat=4)))


@functools.cache
def _problem():
    data = box_problem(x0=0.17, z0=-0.06).model_dump()
    data["design"]["min_decoupling"] = MIN_DECOUPLING
    return load_problem_dict(data, catalog=catalog())


def _kernel_checks(choice: tuple[int, ...], factors: tuple[float, ...] | None) -> dict:
    """``design_checks`` of one design by ``analyze_study`` (constraint → (value, ok)), with
    every mount's stiffness scaled by its factor (None: as catalogued)."""
    problem = _problem()
    if factors is not None:
        names = [m.name for m in problem.mounts]
        problem = problem.with_stiffness_scale(dict(zip(names, factors, strict=True)))
    types = design_space(problem).types_of(np.array(choice))
    result = analyze_study(build_study(problem, types=types))
    return {c.constraint: (c.value, c.ok) for c in result.design_checks}


@functools.cache
def _kernel() -> dict:
    """Per design: nominal checks, and for nominally feasible designs the checks at every
    vertex."""
    out = {}
    for choice in map(tuple, CHOICES.tolist()):
        nominal = _kernel_checks(choice, None)
        feasible = all(ok for _, ok in nominal.values())
        vertices = [_kernel_checks(choice, tuple(f)) for f in VERTICES] if feasible else []
        out[choice] = (nominal, vertices)
    return out


def _robust():
    evaluator = BatchEvaluator(design_space(_problem()))
    return robust_screen(evaluator, CHOICES, TOL)


def _decoupling_margin_is_clear(checks: dict) -> None:
    # engine and kernel compute the share by two eigen-solutions that agree to ~1e-12
    # (batch/test_mut_worst_decoupling.py); every share here is > 1e-6 from the limit (the
    # closest, 0.59990 at a vertex, is 9.5e-5 from it), so the verdicts cannot differ by
    # rounding
    value, _ = checks["min_decoupling"]
    assert abs(value - MIN_DECOUPLING) > 1e-6


def test_the_robust_decoupling_flag_needs_the_limit_at_every_tolerance_vertex():
    kernel = _kernel()
    evaluation, check = _robust()
    assert check.vertices == len(VERTICES) and check.exhaustive
    lost_at_a_vertex = kept_everywhere = 0
    for d, choice in enumerate(map(tuple, CHOICES.tolist())):
        nominal, vertices = kernel[choice]
        _decoupling_margin_is_clear(nominal)
        want = nominal["min_decoupling"][1]
        if vertices:  # feasible at nominal: the limit must hold at all 16 vertices
            for checks in vertices:
                _decoupling_margin_is_clear(checks)
            everywhere = all(checks["min_decoupling"][1] for checks in vertices)
            lost_at_a_vertex += not everywhere
            kept_everywhere += everywhere
            want = want and everywhere
        assert bool(evaluation.decoupling_ok[d]) == want, choice
    # both kinds among the nominally feasible designs, so neither a flag that ignores the
    # vertices nor one that is always False passes
    assert lost_at_a_vertex >= 3 and kept_everywhere >= 3


def test_the_robust_verdict_is_the_kernels_at_nominal_and_at_every_vertex():
    kernel = _kernel()
    evaluation, _ = _robust()
    decided_by_decoupling = 0
    for d, choice in enumerate(map(tuple, CHOICES.tolist())):
        nominal, vertices = kernel[choice]
        # isolation over the box is proven from the all-soft and all-stiff corners (Loewner
        # order); for linear mounts every frequency lies between those corners' values, so
        # the kernel's isolation at the 16 vertices (which include both corners) is the
        # same verdict unless a window falls between two vertex values: not so here, or this
        # equality fails and says so. The load ratings: the nearest static load, over every
        # design and vertex, is 9e-4 relative from its rating, against an engine–kernel
        # agreement of ~1e-9 (batch/test_engine.py)
        want = all(ok for _, ok in nominal.values()) and all(
            ok for checks in vertices for _, ok in checks.values()
        )
        assert bool(evaluation.feasible[d]) == want, choice
        others = all(
            ok
            for checks in vertices
            for name, (_, ok) in checks.items()
            if name != "min_decoupling"
        )
        decided_by_decoupling += bool(vertices) and others and not want
    # designs robust in every other limit that only the vertex decoupling makes infeasible
    assert decided_by_decoupling >= 3
