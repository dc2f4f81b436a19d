"""The batched curve-type static solve (``batch.statics``) against the kernel and itself.

On random problems — random catalogues of progressive force–deflection curves, off-centre
centres of gravity, single bodies and two-body genset-like machines (an engine on a frame
on stiff joints) — and thousands of random designs:

- the batched operating point equals the kernel's damped Newton
  (:func:`mountopt.dynamics.nonlinear.operating_point`, one design at a time);
- it equals the secant iteration from the nominal stiffness (today's iteration, run by the
  same module with the Newton warm start switched off), with random rubber scale factors;
- every load is the curve's force at its compression, and the loads carry the weight;
- the Newton warm start settles every design by itself (no design falls back), and when it
  is cut short the secant fallback still reaches the same point.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.batch import BatchEvaluator, statics
from mountopt.dynamics.assembly import STANDARD_GRAVITY
from mountopt.dynamics.nonlinear import operating_point
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, four_joints
from mountopt.optimize import design_space

PROBLEMS = 8
DESIGNS = 400  # per problem: 3,200 random designs
KERNEL_DESIGNS = 20  # per problem compared with the per-design kernel (the slow side)

# Kernel vs batch: the kernel stops at a residual of 1e-12 ‖F_g‖ (plus its round-off floor),
# the batch when one secant step changes no stiffness value by 1e-13; with 2e8 N/m joints
# against ~1e5-1e6 N/m mounts the compressions carry the stiff part's conditioning, so the
# two agree to ~1e-11 (measured max 3e-12); asserted at 1e-9, the engine tests' LOAD_RTOL.
KERNEL_RTOL = 1e-9
# Newton vs the secant from nominal: both stop at a stiffness change < 1e-13, and the linear
# secant leaves an error of that change / (1 − its rate) (measured max ~1.3e-13 relative).
ITERATION_RTOL = 1e-11
# A load against the curve's force at the returned compression: one product and one division
# in double precision, F(d)/d · d, so a few ulps.
CURVE_RTOL = 1e-14
# Σ loads = weight: a sum of 4-6 loads whose horizontal shares are exactly zero (vertical
# load axes); the static solve's backward error is ~1e-16 ‖C‖ ‖δ‖.
WEIGHT_RTOL = 1e-10


def _curve_type(rng: np.random.Generator, t: int) -> dict:
    """A progressive (stiffening) type: slopes rise along the curve; random scale."""
    scale = rng.uniform(0.5, 3.0)
    steps = rng.uniform(0.001, 0.004, size=int(rng.integers(3, 7)))
    slopes = 3.0e5 * scale * np.cumprod(1.0 + rng.uniform(0.05, 0.8, size=len(steps)))
    deflection = np.concatenate([[0.0], np.cumsum(steps)])
    force = np.concatenate([[0.0], np.cumsum(slopes * steps)])
    k_y = float(slopes[0] * rng.uniform(0.8, 1.5))
    return {
        "name": f"C{t}",
        "stiffness": [k_y * rng.uniform(0.3, 0.8), k_y, k_y * rng.uniform(0.3, 0.8)],
        "damping": [400.0, 1000.0, 400.0],
        "force_deflection": [[float(d), float(f)] for d, f in zip(deflection, force, strict=True)],
        "dynamic_ratio": float(rng.uniform(1.0, 1.6)),
        "load_range": [1.0, 1.0e6],
        "price": 10.0 + t,
        "source": "test",
    }


def _problem(seed: int):
    """A random machine on 4-6 curve mounts; odd seeds are two-body gensets."""
    rng = np.random.default_rng(seed)
    mounts = int(rng.integers(4, 7))
    points = [(-0.9, -0.45), (-0.9, 0.45), (0.9, -0.45), (0.9, 0.45), (0.0, -0.5), (0.1, 0.5)]
    types = [_curve_type(rng, t) for t in range(int(rng.integers(3, 6)))]
    cog = [rng.uniform(-0.35, 0.35), rng.uniform(0.1, 0.6), rng.uniform(-0.2, 0.2)]
    data = box_machine(
        f"random {seed}",
        float(rng.uniform(300.0, 1500.0)),
        cog,
        {f"M{i + 1}": [x, 0.0, z] for i, (x, z) in enumerate(points[:mounts])},
        inertia=[[60.0, 0, 0], [0, 150.0, 0], [0, 0, 120.0]],
        body="frame",
        types=[t["name"] for t in types],
        speed_range=[25.0, 50.0],
        design={"objective": "transmissibility"},
    )
    if seed % 2:
        data["bodies"].append(
            {
                "name": "engine",
                "mass": float(rng.uniform(500.0, 2000.0)),
                "cog": [rng.uniform(-0.3, 0.3), rng.uniform(0.5, 0.8), rng.uniform(-0.1, 0.1)],
                "inertia": [[110.0, 0, 0], [0, 260.0, 0], [0, 0, 220.0]],
            }
        )
        data["joints"] = four_joints(("engine", "frame"), (-0.5, 0.6), (-0.3, 0.3), 0.35)
    catalog = Catalog.from_data([("test.toml", {"family": "T", "types": types})])
    return load_problem_dict(data, catalog=catalog)


@pytest.fixture(scope="module", params=range(PROBLEMS))
def case(request):
    problem = _problem(request.param)
    space = design_space(problem)
    evaluator = BatchEvaluator(space)
    rng = np.random.default_rng(100 + request.param)
    groups = np.stack([rng.integers(0, n, DESIGNS) for n in space.group_sizes], axis=1)
    choice = space.mount_indices(groups)
    state = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    return problem, space, evaluator, groups, choice, state


def _rows_close(actual: np.ndarray, desired: np.ndarray, rtol: float) -> None:
    """Per design, max |a − b| ≤ rtol · max |b| (a design's small entries are judged on its
    scale, not their own)."""
    assert np.isfinite(actual).all() and np.isfinite(desired).all()
    scale = np.abs(desired).reshape(len(desired), -1).max(axis=1)
    error = np.abs(actual - desired).reshape(len(desired), -1).max(axis=1)
    assert np.all(error <= rtol * scale), float((error / scale).max())


def test_batched_operating_point_equals_the_kernels_newton_per_design(case):
    problem, space, _, groups, _, state = case
    for d in range(KERNEL_DESIGNS):
        study = build_study(problem, types=space.types_of(groups[d]))
        point = operating_point(study.model, study.curves, study.dynamic_ratios)
        mounts = [s for s, e in enumerate(study.model.elements) if e.is_mount]
        axes = np.array([study.model.elements[s].axes for s in mounts])
        load = -np.einsum("sab,sb->sa", axes, point.static.force[mounts])[:, 1]
        _rows_close(
            state.compression[d : d + 1], point.static.compression[mounts][None], KERNEL_RTOL
        )
        _rows_close(state.load[d : d + 1], load[None], KERNEL_RTOL)
        _rows_close(state.coordinates[d : d + 1], point.static.coordinates[None], KERNEL_RTOL)


def _todays_iteration(evaluator, choice, scale):
    """The secant loop as it stood before the Newton start (batch-wide, 60 steps from the
    nominal stiffness): compressions, loads, and per design its last relative change."""
    layout, tables = evaluator.layout, evaluator.candidates
    k = statics.per_mount(tables.k, choice) * scale[..., None]
    index, bases = statics._free_motions(layout, k)
    translational = layout.jacobians[:, :3].reshape(-1, layout.jacobians.shape[-1])
    for _ in range(60):
        _, compression = statics._solve(layout, k, index, bases, translational)
        updated = statics._secant_update(tables, choice, scale, compression, k)
        change, k = statics._relative_change(updated, k), updated
        if change.max() < 1e-13:
            break
    return compression, k[..., 1] * compression, change


def test_newton_start_reaches_todays_point_wherever_today_converged_and_the_kernels_elsewhere(
    case,
):
    problem, space, evaluator, groups, choice, _ = case
    scale = np.random.default_rng(7).uniform(0.8, 1.2, size=choice.shape)
    newton = statics.static_state(evaluator.layout, evaluator.candidates, choice, scale)
    compression, load, change = _todays_iteration(evaluator, choice, scale)
    settled = change < statics._SECANT_RTOL
    _rows_close(newton.compression[settled], compression[settled], ITERATION_RTOL)
    _rows_close(newton.load[settled], load[settled], ITERATION_RTOL)
    # Where the secant did not settle in 60 steps (it cycles on some stiff two-body designs)
    # its answer was wrong by up to a few %; the new one is the kernel's (scale 1 there).
    unsettled = np.flatnonzero(~settled)
    if unsettled.size:
        ones = statics.static_state(evaluator.layout, evaluator.candidates, choice[unsettled])
        for row, d in enumerate(unsettled[:KERNEL_DESIGNS]):
            study = build_study(problem, types=space.types_of(groups[d]))
            point = operating_point(study.model, study.curves, study.dynamic_ratios)
            mounts = [s for s, e in enumerate(study.model.elements) if e.is_mount]
            _rows_close(
                ones.compression[row : row + 1],
                point.static.compression[mounts][None],
                KERNEL_RTOL,
            )


def test_each_load_is_its_curve_at_its_compression_and_the_loads_carry_the_weight(case):
    problem, _, evaluator, _, choice, state = case
    tables = evaluator.candidates
    seen = np.zeros(choice.shape, dtype=bool)
    for (s, t), curve in tables.curves.items():
        sel = choice[:, s] == t
        np.testing.assert_allclose(
            state.load[sel, s], curve.force(state.compression[sel, s]), rtol=CURVE_RTOL
        )
        seen[sel, s] = True
    assert seen.all()  # every mount of every design is a curve mount here
    weight = STANDARD_GRAVITY * sum(b.mass for b in problem.bodies)
    np.testing.assert_allclose(state.load.sum(axis=1), weight, rtol=WEIGHT_RTOL)


def test_newton_settles_every_design_without_the_fallback(case):
    _, _, evaluator, _, choice, _ = case
    layout, tables = evaluator.layout, evaluator.candidates
    factor = np.ones(choice.shape)
    nominal = statics.per_mount(tables.k, choice)
    index, bases = statics._free_motions(layout, nominal)
    translational = layout.jacobians[:, :3].reshape(-1, layout.jacobians.shape[-1])
    k, delta, _, settled = statics._newton(
        layout, tables, choice, factor, nominal, (index, bases), translational
    )
    # Every design settled (every mount is a curve mount), and meets the residual test.
    assert settled.all()
    assert statics.equilibrium_met(layout, k, delta).all()
    _, compression = statics._solve(layout, k, index, bases, translational)
    # The secant loop's acceptance test: one more secant step changes (almost) nothing. The
    # change of a settled design is round-off, up to ~4e-13 with the 2e8 N/m joints (so the
    # loop may take a step or two more); 1e-11 is far below any unsettled design's ≥ 1e-7.
    change = statics._relative_change(
        statics._secant_update(tables, choice, factor, compression, k), k
    )
    assert np.all(change < 1e-11), float(change.max())


def test_a_newton_cut_short_falls_back_to_todays_iteration(case, monkeypatch):
    _, _, evaluator, _, choice, _ = case
    compression, load, change = _todays_iteration(evaluator, choice, np.ones(choice.shape))
    monkeypatch.setattr(statics, "_NEWTON_ITERATIONS", 1)  # no design can settle in one step
    fallback = statics.static_state(evaluator.layout, evaluator.candidates, choice)
    settled = change < statics._SECANT_RTOL
    _rows_close(fallback.compression[settled], compression[settled], ITERATION_RTOL)
    _rows_close(fallback.load[settled], load[settled], ITERATION_RTOL)
