"""A ``floor_force`` sweep's table by the compiled running vectors equals the LAPACK path's.

The sweep reads the ``floor_force`` objective from ``BatchEvaluator.running_responses``, whose
vectors now come from the compiled verified solve (``ResponseKernel.running_vectors``).
Beyond one constant set of forces, T and the displacement come from it too. Against the same
sweep with every design's vectors from LAPACK (``ResponseKernel.vectors``, the path every
design took before): the columns read from the running vectors (the floor force; with
non-constant forces also T and the displacement) agree to 1e-12 (two exact solves of the same
systems; measured ≤ 2e-15 on the 78 125-design benchmark), and every other column is
bit-identical (the screen, and T by its own kernel under constant forces). Checked on
the box with a constant force and on the box with an unbalance, a tabled torque and two
operating ranges, with lossy and with tabled candidates.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import compiled
from mountopt.batch.responses import ResponseKernel
from mountopt.sweep import run_sweep

from ..batch.cases import box
from ..excitations.test_engine_running import running_box

pytestmark = pytest.mark.skipif(not compiled.available, reason="numba is not installed")


def _lapack_vectors(self, choice, k, b, eta, factor, omega, loads_hat):
    z = self.mount_coefficients(choice, k, b, eta, factor, omega)
    return self.vectors(z, omega, loads_hat)


def _problem(which: str, kind: str):
    if which == "constant":
        return box(kind, objective="floor_force")
    problem = running_box(kind)
    return problem.model_copy(
        update={"design": problem.design.model_copy(update={"objective": "floor_force"})}
    )


@pytest.mark.parametrize(("which", "kind"), [("constant", "loss"), ("running", "tables")])
def test_floor_force_sweep_equals_the_lapack_path(which, kind, monkeypatch):
    problem = _problem(which, kind)
    fast = run_sweep(problem, load=True).table.to_pandas()
    monkeypatch.setattr(ResponseKernel, "running_vectors", _lapack_vectors)
    slow = run_sweep(problem, load=True).table.to_pandas()
    assert list(fast.columns) == list(slow.columns) and "floor_force_n" in fast.columns
    assert np.isfinite(fast["floor_force_n"]).sum() > 0
    running = {"floor_force_n", "objective"}
    if which == "running":
        running |= {"transmissibility", "displacement_m"}
    for column in fast.columns:
        if column in running:
            np.testing.assert_allclose(fast[column], slow[column], rtol=1e-12, atol=0)
        else:
            assert fast[column].equals(slow[column]), column
