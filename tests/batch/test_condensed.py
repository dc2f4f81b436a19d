"""The engine's suspension frequencies on stiff-joint machines equal ``analyze``'s to 1e-12.

``analyze`` condenses stiff joints (:mod:`mountopt.dynamics.condensation`); the engine does the
same batched (:mod:`mountopt.batch.condensed`). Machine: the five-body lathe of
``problems/lathe-select.toml`` (sixteen joints) on linear candidate types, with its joints at
10⁹ N/m as shipped, 100 and 10⁴ times stiffer. Without the condensation the whole model's
eigenvalues carry an absolute error of about ε ω²_max (measured 8.9e-10, 1.2e-7 and 5.7e-6
of the refined modes on these designs), so a
tolerance of 1e-12 fails without it (checked below on the same designs).

Which modes: those ``analyze`` refines (its ``undamped_modes_condensed`` says how many: the
suspension modes whose Guyan value is at most CONTRACTION · μ_min). A suspension mode above
that rule is not refined by either side and keeps each side's own eigen-solver floor (scipy's
generalised ``eigh`` in ``analyze``, whitened ``eigvalsh`` here): those are held to 1e-9.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.batch import BatchEvaluator
from mountopt.batch.modes import natural_modes
from mountopt.dynamics import assemble
from mountopt.dynamics.condensation import undamped_modes_condensed
from mountopt.dynamics.support import free_motions_of
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from .cases import ROOT, catalog, random_designs, reference, shipped

# Both sides run the same exact iteration to a relative change of 1e-14 from different
# starting matrices (batch products of projected bases against the assembled model);
# measured agreement 8.6e-15 … 1.2e-14 on the refined modes; 1e-12 leaves a factor 80.
SUSPENSION_RTOL = 1e-12
# Unrefined modes: two solvers' floors ε ω²_max / ω² (measured up to 4.3e-11 with 1e9 N/m).
FLOOR_RTOL = 1e-9


def refined_count(problem, groups) -> int:
    """How many modes ``analyze``'s condensation recomputes for this design."""
    space = design_space(problem)
    model = static_summary(build_study(problem, types=space.types_of(groups))).model
    return undamped_modes_condensed(model, assemble(model), free_motions_of(model).vectors)[1]


def stiff_lathe(joint_scale: float):
    """lathe-select with linear soft/medium/hard candidates and joints × joint_scale."""
    data = shipped("lathe-select.toml").to_dict()
    for joint in data["joints"]:
        joint["stiffness"] = [joint_scale * k for k in joint["stiffness"]]
    for mount in data["mounts"]:
        mount["types"] = ["soft", "medium", "hard"]
        mount.pop("type", None)
    data.pop("catalogs", None)
    return load_problem_dict(data, base_dir=ROOT / "problems", catalog=catalog("linear"))


@pytest.fixture(
    scope="module", params=[1.0, 100.0, 1e4], ids=["joints 1e9", "joints 1e11", "joints 1e13"]
)
def lathe(request):
    problem = stiff_lathe(request.param)
    groups = random_designs(problem, 8, seed=int(request.param))
    evaluator = BatchEvaluator(design_space(problem))
    expected = np.array([[m.frequency_hz for m in reference(problem, g).modes[:6]] for g in groups])
    refined = np.arange(6)[None, :] < np.array([refined_count(problem, g) for g in groups])[:, None]
    assert refined[:, 0].all()  # the lowest mode is refined on every design
    return evaluator, groups, expected, refined


def test_suspension_frequencies_equal_analyze(lathe):
    evaluator, groups, expected, refined = lathe
    got = evaluator.screen(groups).frequency_hz[:, :6]
    np.testing.assert_allclose(got[refined], expected[refined], rtol=SUSPENSION_RTOL, atol=0)
    np.testing.assert_allclose(got[~refined], expected[~refined], rtol=FLOOR_RTOL, atol=0)


def test_without_the_condensation_the_floor_shows(lathe):
    """The same designs through the whole model's eigvalsh alone miss 1e-12 (so the test
    above can fail)."""
    evaluator, groups, expected, refined = lathe
    choice = evaluator.space.mount_indices(groups)
    state = evaluator.operating_point(groups)
    omega2, _ = natural_modes(
        evaluator.layout, evaluator.candidates, choice, state.stiffness, np.ones(choice.shape)
    )
    plain = np.sqrt(omega2[:, :6]) / (2 * np.pi)
    error = np.abs(plain - expected) / expected
    assert np.max(error[refined]) > 10 * SUSPENSION_RTOL
