"""`dynamics.static_state` refuses a machine whose stiffnesses are too far apart for double
precision, with its exact message, though the structure restrains every motion.

Written for issue 19: the message of this branch (``static._solve_on_restrained``) was read by
no test, so an upper-cased copy survived.

The machine: the two-body reference machine with its joints at 1e30 N/m on mounts of about
1e6 N/m. The ratio, 1e24, is beyond 1/ε ≈ 4.5e15: in double precision the six suspension
pivots of C, each about 1e6, are the difference of terms of 1e30 whose round-off (≈ 1e14)
swamps them, and the Cholesky factorisation meets a non-positive pivot (it does on every one
of 28 variants tried, joints 1e27–1e32 N/m and mounts scaled 0.5–3.3×). Nothing is free in the
structure: the joints and mounts hold every motion, so the other refusal (a free motion
gravity loads) does not apply.
"""

from __future__ import annotations

import pytest

from mountopt.dynamics import UnderSupportedError, assemble, static_state
from mountopt.dynamics.support import free_motions_of

from ..dynamics.reference_models import two_bodies_on_mounts


def test_stiffnesses_too_far_apart_for_double_precision_are_refused_with_the_exact_message():
    model = two_bodies_on_mounts(joint_stiffness=1e30)
    assert free_motions_of(model).count == 0  # every motion restrained by the structure
    with pytest.raises(
        UnderSupportedError,
        match=r"^the mounts cannot carry the weight: the stiffness matrix is singular to double "
        r"precision although every motion is restrained \(stiffnesses too far apart\)$",
    ):
        static_state(model, assemble(model))


def test_the_same_machine_with_joints_within_double_precision_is_carried():
    # Joints at 1e12 N/m (ratio 1e6 to the mounts): solved, and the floor carries the weight
    # (the sum of the mount forces, 1e-9 relative: Cholesky of condition ~1e7 leaves ~1e-9).
    model = two_bodies_on_mounts(joint_stiffness=1e12)
    state = static_state(model, assemble(model))
    weight = sum(b.mass for b in model.bodies) * model.gravity
    mounts = [i for i, e in enumerate(model.elements) if e.is_mount]
    assert -state.force[mounts, 1].sum() == pytest.approx(weight, rel=1e-9)
