"""The LAPACK path of the running responses (``ResponseKernel._coefficient_vectors``: every
mount's k(1 + iη) + iΩb, or its table's values, at each frequency, then direct solves)
against ``analyze``.

That path serves every design with a frequency-tabled mount, any design the compiled solve's
backward-error check rejects, and every design where numba is not installed. Checked here
through the engine's public ``running_responses``: the floor-force ratio T and the
``floor_force`` objective of each design equal ``analyze``'s (the per-design numpy kernel,
its own solves), on tabled candidates (translational table values, rotational constants) and,
with the compiled solve switched off, on lossy and on overdamped candidates (where the
damping b carries the response).

Written for issue 19: a mutant that passed no damping to the mount coefficients survived
(no test of the selection reached this path).
"""

from __future__ import annotations

import pytest

from mountopt.batch import BatchEvaluator, compiled
from mountopt.optimize import design_space

from .cases import box, random_designs, reference

# Both sides are direct LU solves of the same complex 6 × 6 systems, assembled in other
# orders: measured agreement ≤ 4e-14; 1e-12 is far below a dropped or changed term.
RTOL = 1e-12


def _check_against_analyze(problem, count: int, seed: int) -> None:
    designs = random_designs(problem, count, seed=seed)
    running = BatchEvaluator(design_space(problem)).running_responses(designs)
    for d, groups in enumerate(designs):
        want = reference(problem, groups)
        assert running.transmissibility[d] == pytest.approx(want.transmissibility, rel=RTOL)
        assert running.floor_force[d] == pytest.approx(want.floor_force_n, rel=RTOL)


def test_running_responses_of_tabled_designs_equal_analyze():
    problem = box("tables", objective="floor_force")
    designs = random_designs(problem, 4, seed=21)
    evaluator = BatchEvaluator(design_space(problem))
    tabled = evaluator.candidates.has_table(evaluator.space.mount_indices(designs)).any(axis=1)
    assert tabled.all()  # these designs take the LAPACK path
    _check_against_analyze(problem, 4, 21)


@pytest.mark.parametrize("kind", ["loss", "overdamped"])
def test_running_responses_without_numba_equal_analyze(kind, monkeypatch):
    monkeypatch.setattr(compiled, "available", False)
    _check_against_analyze(box(kind, objective="floor_force"), 3, 22)
