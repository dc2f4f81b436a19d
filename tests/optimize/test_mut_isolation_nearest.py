"""The last isolation message of `optimize/diagnose._isolation_explanation`: no design isolates,
yet the softest assignment has no mode in the window (issue 19, mutation testing).

A mutant that formatted the nearest design's frequencies from ``None`` instead of that
design's screen row survived: no selected test reached the branch, and the last analysis held
it reachable only with tabled or curve mounts, because the softest assignment of linear mounts
(Loewner-minimal) then is isolated itself. That holds only when the candidates are ordered on
every axis. The "softest assignment" of the code (``_extreme_assignments``) takes, per mount
and per local axis, the least stiffness over the candidates: with two types that cross (A soft
sideways and stiff vertically, B the reverse) it is a blend no real design has. Its modes all
lie below the window, while every real design has a mount stiff along some axis a, so its
highest eigenvalue is at least the Rayleigh quotient of a unit translation along a, Σ k_a/m ≥
2.4e6/600 (2π·10.07 Hz)², inside the window [10/√2, 60·√2] = [7.07, 84.85] Hz.

The reference is the numpy kernel: ``analyze_study`` of each of the 16 designs for its modes,
and the window depth of `optimize/closest.window_depth`'s docstring written out here (a mode
at f inside [lo, hi] adds min(f/lo − 1, 1 − f/hi)) to find the rated design nearest isolation,
which the message must describe.
"""

from __future__ import annotations

import itertools
import re

import numpy as np

from mountopt.analysis import analyze_study, build_study
from mountopt.optimize import design_space, solve

from .small_problems import box_problem

SPEED = (10.0, 60.0)  # Hz
RATIO = 1.4142135623730951
LO, HI = SPEED[0] / RATIO, SPEED[1] * RATIO  # the forbidden window [Hz]
# stiffness [x, y, z] (y vertical) [N/m], damping [N s/m], load rating [N], price
CROSSED = {
    "A": ([5.0e4, 2.4e6, 5.0e4], [100.0, 400.0, 100.0], [1.0, 1.0e5], 10.0),
    "B": ([2.4e6, 5.0e4, 2.4e6], [400.0, 100.0, 400.0], [1.0, 1.0e5], 11.0),
}
# the per-axis least stiffness of the two: what the diagnosis calls the softest assignment
BLEND = {"C": ([5.0e4, 5.0e4, 5.0e4], [100.0, 100.0, 100.0], [1.0, 1.0e5], 10.0)}
NEAREST = re.compile(
    r"; the nearest design has (?P<f>[\d.]+(?:, [\d.]+)*) Hz inside "
    r"\[(?P<lo>[\d.]+), (?P<hi>[\d.]+)\] Hz$"
)


def _kernel(problem) -> list[tuple[tuple[int, ...], object]]:
    """(choice, ``analyze_study`` result) of every design of the problem."""
    space = design_space(problem)
    return [
        (choice, analyze_study(build_study(problem, types=space.types_of(np.array(choice)))))
        for choice in itertools.product(*(range(n) for n in space.group_sizes))
    ]


def _depth(frequency_hz: np.ndarray) -> float:
    inside = frequency_hz[(frequency_hz >= LO) & (frequency_hz <= HI)]
    return float(np.minimum(inside / LO - 1.0, 1.0 - inside / HI).sum())


def test_the_premises_no_real_design_isolates_but_the_per_axis_softest_blend_does():
    designs = _kernel(box_problem(speed=SPEED, candidates=("A", "B"), types=CROSSED))
    assert len(designs) == 16
    for choice, result in designs:
        assert result.isolation.ok is False, choice
        # the Rayleigh bound of the docstring: the highest mode is at least 10.07 Hz
        assert max(m.frequency_hz for m in result.modes) >= 10.07, choice
    ((_, blend),) = _kernel(box_problem(speed=SPEED, candidates=("C",), types=BLEND))
    assert blend.isolation.ok is True
    assert max(m.frequency_hz for m in blend.modes) < LO


def test_the_message_gives_the_in_window_modes_of_the_rated_design_nearest_isolation():
    problem = box_problem(speed=SPEED, candidates=("A", "B"), types=CROSSED)
    result = solve(problem)
    assert result.status == "infeasible"
    assert result.infeasibility.constraint == "isolation"
    message = result.infeasibility.message
    assert message.startswith(
        f"no type assignment keeps every natural frequency outside [{LO:.2f}, {HI:.2f}] Hz"
    )
    found = NEAREST.search(message)
    assert found, message
    assert (found["lo"], found["hi"]) == (f"{LO:.2f}", f"{HI:.2f}")
    # the kernel's design nearest isolation among those within their load ratings (the
    # kernel's load_range checks; 4 of the 16 put a mount in tension, below 1 N)
    designs = _kernel(problem)
    rated = [
        all(c.ok for c in kernel.design_checks if c.constraint.startswith("load_range:"))
        for _, kernel in designs
    ]
    assert 0 < sum(rated) < len(designs)
    frequencies = [np.array([m.frequency_hz for m in kernel.modes]) for _, kernel in designs]
    depths = np.where(rated, [_depth(f) for f in frequencies], np.inf)
    order = np.argsort(depths)
    # a unique nearest design: the next is 0.05 deeper (window depths are sums of relative
    # distances, ~1; engine and kernel frequencies agree to 1e-9 relative)
    assert depths[order[1]] - depths[order[0]] > 0.05
    nearest = frequencies[order[0]]
    want = nearest[(nearest >= LO) & (nearest <= HI)]
    got = np.array([float(f) for f in found["f"].split(", ")])
    # printed to 2 decimals: within half a unit of the last digit (plus the 1e-9 agreement)
    assert got.shape == want.shape
    np.testing.assert_allclose(got, want, rtol=0.0, atol=0.005 + 1e-9)
    # the second-nearest design's modes in the window differ, so another design's fails
    second = frequencies[order[1]]
    other = second[(second >= LO) & (second <= HI)]
    assert other.shape != want.shape or np.max(np.abs(other - want)) > 0.01
