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


def test_a_stiffness_scale_per_mount_scales_the_statics_and_the_frequencies():
    # The robust screen's rubber tolerance: mount s of design d gets stiffness
    # scale[d, s]·k. Written out here from DESIGN §2 for the box (plain_reference's
    # numbers and Jacobians): C = Σ_s scale_s G_sᵀ diag(k_s) G_s, loads −scale_s k_y (G_s δ)_y
    # with C δ = F_g, frequencies from eigh(C, M). Tolerances 1e-9 as above.
    import scipy.linalg

    from ..optimize.plain_reference import G, _jacobian

    case = BoxCase()
    problem = box_problem()
    evaluator = BatchEvaluator(design_space(problem))
    rng = np.random.default_rng(5)
    choices = rng.integers(0, 3, size=(6, 4))
    scale = rng.uniform(0.8, 1.2, size=(6, 4))
    screen = evaluator.screen(choices, scale=scale)
    names = ("soft", "medium", "hard")
    ax, ay, az = case.size
    m = case.mass
    mass = np.diag([m, m, m, m / 12 * (ay**2 + az**2), m / 12 * (ax**2 + az**2),
                    m / 12 * (ax**2 + ay**2)])  # fmt: skip
    cog = np.array([case.x0, case.height, case.z0])
    jac = [_jacobian(np.array(p), cog) for p in case.points]
    for d in range(len(choices)):
        k = [scale[d, s] * np.array(TYPES[names[c]][0]) for s, c in enumerate(choices[d])]
        stiffness = sum(j.T @ np.diag(ks) @ j for j, ks in zip(jac, k, strict=True))
        delta = scipy.linalg.solve(stiffness, [0.0, -m * G, 0.0, 0.0, 0.0, 0.0], assume_a="pos")
        load = [-(ks[1] * (j @ delta)[1]) for j, ks in zip(jac, k, strict=True)]
        np.testing.assert_allclose(screen.load[d], load, rtol=1e-9)
        freq = np.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)) / (2 * np.pi)
        np.testing.assert_allclose(screen.frequency_hz[d], freq, rtol=1e-9)


def test_a_batch_mixing_stiffness_patterns_screens_each_design_as_alone():
    # One type has rotational stiffness, the others none: a batch mixing them has designs
    # of different zero-stiffness patterns, whose free motions the screen finds per
    # pattern. Each design's frequencies must equal those of the design screened alone (a
    # batch of one pattern), to 1e-9 (the same eigensolver on the same matrices), and none
    # is a free motion (every mount is stiff in translation).
    from mountopt.model import Catalog

    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "price": p, "source": "test"}
        for n, (k, b, r, p) in TYPES.items()
    ]
    entries[1]["rotational_stiffness"] = [2.0e3, 3.0e3, 2.0e3]
    types = Catalog.from_data([("test.toml", {"family": "T", "types": entries})])
    problem = load_problem_dict(box_problem().model_dump(), catalog=types)
    evaluator = BatchEvaluator(design_space(problem))
    choices = np.array([[0, 0, 0, 0], [1, 1, 1, 1], [0, 1, 2, 1], [2, 2, 0, 0]])
    mixed = evaluator.screen(choices)
    assert np.all(mixed.frequency_hz > 0.0)
    for i, choice in enumerate(choices):
        alone = evaluator.screen(choice[None])
        np.testing.assert_allclose(mixed.frequency_hz[i], alone.frequency_hz[0], rtol=1e-9)
        np.testing.assert_allclose(mixed.load[i], alone.load[0], rtol=1e-9)
