"""Which free motions leave a batched design without a static state (``_static_coordinates``).

The rule (its docstring): δ = C⁻¹ F_g on the complement of the free motions, nan only for a
design "whose mounts leave a free motion that gravity moves". mutmut_23 (``work >= 1e-9 |F_g|``
for ``>``) passed every test: it also refuses a free motion gravity does not move when there is
no gravity load on the kept coordinates (a machine analysed in horizontal coordinates only,
``dofs`` without the vertical), where the static state is δ = 0.

The 600 kg box of ``small_problems``, its mounts given no stiffness along one global axis, so
that translation is free. References: the residual of C δ = F_g (δ must solve it where gravity
does no work on the free motion), and the closed forms δ = 0 without gravity, nan where gravity
moves the free motion (vertical translation with no vertical stiffness).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mountopt.batch.statics import _static_coordinates
from mountopt.optimize import design_space
from mountopt.optimize.evaluate import LayoutEvaluator

from ..optimize.small_problems import box_problem


@pytest.fixture(scope="module")
def layout():
    layout = LayoutEvaluator(design_space(box_problem())).layout
    assert np.allclose(layout.model.elements[0].axes, np.eye(3))  # local axes are global
    return layout


def _free_along(layout, axis: int):
    """C with no mount stiffness along global ``axis`` (a stack of one), and the free motion."""
    k = np.tile([2.0e5, 4.0e5, 2.4e5, 0.0, 0.0, 0.0], (1, len(layout.jacobians), 1))
    k[..., axis] = 0.0
    c = layout.stiffness(k, whitened=False)
    free = np.zeros((layout.n, 1))
    free[axis, 0] = 1.0  # the body's translation along that axis
    np.testing.assert_allclose(c @ free, 0.0, atol=1e-6)  # it is free
    return c, free


def test_a_free_horizontal_motion_under_gravity_keeps_the_static_state(layout):
    c, free = _free_along(layout, 0)  # x: gravity (along −y) does no work on it
    delta = _static_coordinates(layout, c, np.zeros(1, int), [free])
    assert np.isfinite(delta).all()
    residual = c[0] @ delta[0] - layout.gravity
    assert np.abs(residual).max() <= 1e-9 * np.abs(layout.gravity).max()


def test_without_a_gravity_load_a_free_motion_leaves_the_machine_at_rest(layout):
    weightless = copy.copy(layout)
    weightless.gravity = np.zeros_like(layout.gravity)  # no vertical coordinate kept
    c, free = _free_along(layout, 0)
    delta = _static_coordinates(weightless, c, np.zeros(1, int), [free])
    np.testing.assert_array_equal(delta, 0.0)  # nothing loads it: δ = 0, not "no state"


def test_a_free_vertical_motion_under_gravity_has_no_static_state(layout):
    c, free = _free_along(layout, 1)  # y: gravity moves it
    delta = _static_coordinates(layout, c, np.zeros(1, int), [free])
    assert np.isnan(delta).all()
