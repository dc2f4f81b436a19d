"""The condensed low modes are the written model's, checked by an element-wise Rayleigh quotient.

Reference: for a mode shape φ, ω² = Σ_s Σ_a k_sa (G_s φ)_a² / φᵀMφ, each element's strain
energy summed as a positive term. Unlike φᵀCφ it has no cancellation of the 10⁹ N/m joint
terms, so its round-off is ~ε relative; its error in the shape is second order. The full
eigensolver carries an absolute floor ε ω²_max on ω² (a few 1e-10 on the lathe's 0.9 Hz mode);
the condensed iteration must not (1e-13, a few hundred ε).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.analysis.build import build_study
from mountopt.analysis.statics import static_summary
from mountopt.dynamics.assembly import assemble
from mountopt.dynamics.condensation import undamped_modes_condensed
from mountopt.dynamics.support import free_motions_of

ROOT = Path(__file__).resolve().parents[2]


def _rayleigh_hz(model, mass: np.ndarray, phi: np.ndarray) -> float:
    strain = model.element_jacobians @ phi  # (elements, 6) local deformations
    k6 = np.array([e.stiffness6 for e in model.elements]).reshape(-1, 6)
    return float(np.sqrt(np.sum(k6 * strain**2) / (phi @ mass @ phi)) / (2 * np.pi))


@pytest.mark.parametrize("types", ["ES 1x50", "ES 3x50"])
def test_condensed_lathe_modes_equal_their_rayleigh_quotient(types):
    problem = mountopt.load_problem(ROOT / "problems" / "lathe-select.toml")
    problem = problem.with_stiffness_scale({"M1": 1.25, "M4": 1.25, "M2": 0.8, "M3": 0.8})
    design = problem.with_types({m: types for m in ("M1", "M2", "M3", "M4")})
    model = static_summary(build_study(design)).model
    matrices = assemble(model)
    modes, replaced = undamped_modes_condensed(model, matrices, free_motions_of(model).vectors)
    assert replaced >= 1  # the lathe's joints are stiff enough for the condensation to run
    for r in range(replaced):
        reference = _rayleigh_hz(model, matrices.mass, modes.shapes[:, r])
        assert modes.omega[r] / (2 * np.pi) == pytest.approx(reference, rel=1e-13)
