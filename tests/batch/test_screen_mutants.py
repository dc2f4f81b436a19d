"""The batched screen's constraint flags against a plain per-design reference.

`batch/test_engine.py` compares frequencies, loads and the isolation verdict with the kernel;
here every flag of the screen (load range, static deflection, tilt) is compared, design by
design, with the verdict written out from the plain reference's numbers
(`optimize/plain_reference.py`: numpy/scipy per design, no mountopt code).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.plain_reference import BoxCase, every_design
from ..optimize.small_problems import TYPES, box_problem, catalog


def test_load_range_is_met_only_when_every_mount_is_within_its_rating():
    # All 81 designs of the box. A design meets the load range when each of its four mounts
    # carries a static load inside its type's rating (DESIGN §5). Loads to 1e-9 relative
    # (one 6×6 solve each side); the verdicts must be equal, and the designs include some
    # with one, two and three mounts outside their ratings, so "any" for "all" fails.
    problem = box_problem()
    evaluator = BatchEvaluator(design_space(problem))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    screen = evaluator.screen(choices)
    outside_counts = set()
    for i, plain in enumerate(every_design(BoxCase())):
        np.testing.assert_allclose(screen.load[i], plain.load_n, rtol=1e-9)
        ranges = np.array([TYPES[t][2] for t in plain.types])
        inside = (plain.load_n >= ranges[:, 0]) & (plain.load_n <= ranges[:, 1])
        assert bool(screen.load_ok[i]) == bool(inside.all()), plain.types
        outside_counts.add(int((~inside).sum()))
    assert {0, 1, 2} <= outside_counts


@pytest.mark.parametrize("limit_scale", [0.5, 1.0, 2.0])
def test_deflection_and_tilt_flags_follow_their_limits(limit_scale):
    # max_static_deflection and max_tilt set at a scale of the median design's values: the
    # flag of each design is "its largest compression (tilt) is at most the limit", from
    # the compressions and tilts of a screen without the limits (batch/test_engine.py checks
    # the compressions against the kernel). At scale 1 the limit is the value of the median
    # design itself (81 designs), so a design sits exactly on it: closed, not open.
    base = box_problem()
    evaluator = BatchEvaluator(design_space(base))
    choices = np.array(list(itertools.product(range(3), repeat=4)))
    screen = evaluator.screen(choices)
    deflection = screen.compression.max(axis=1)
    limit_d = float(np.median(deflection) * limit_scale)
    limit_t = float(np.median(screen.tilt_rad) * limit_scale)
    data = base.model_dump()
    data["design"].update(max_static_deflection=limit_d, max_tilt=limit_t)
    problem = load_problem_dict(data, catalog=catalog())
    flags = BatchEvaluator(design_space(problem)).screen(choices)
    np.testing.assert_array_equal(flags.deflection_ok, deflection <= limit_d)
    np.testing.assert_array_equal(flags.tilt_ok, screen.tilt_rad <= limit_t)
    if limit_scale == 1.0:  # both verdicts occur
        assert 0 < flags.deflection_ok.sum() < len(choices)
        assert 0 < flags.tilt_ok.sum() < len(choices)
