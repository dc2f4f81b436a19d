"""Small reference models shared by the kernel tests."""

from __future__ import annotations

import numpy as np

from mountopt.dynamics import ElasticElement, Model, box_body, combine_bodies


def box_on_four_mounts(
    size=(1.2, 0.6, 0.8),
    density=2000.0,
    height=0.5,
    half_span=(0.5, 0.3),
    stiffness=(2.0e5, 5.0e5, 3.0e5),
    damping=(0.0, 0.0, 0.0),
) -> Model:
    """A homogeneous box whose centre of mass is ``height`` above four identical mounts.

    The mounts sit at (±a, 0, ±c) with (a, c) = ``half_span``: the layout is doubly symmetric.
    """
    body = box_body("box", size, (0.0, height, 0.0), density)
    a, c = half_span
    mounts = [
        ElasticElement(
            f"M{i}", 0, None, (sx * a, 0.0, sz * c), stiffness=stiffness, damping=damping
        )
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    return Model((body,), tuple(mounts))


def two_bodies_on_mounts(joint_stiffness: float = 1e12, damping_scale: float = 1.0) -> Model:
    """An asymmetric two-body machine: a base on four unequal, rotated mounts, a head on top.

    The damping is not proportional to the stiffness, so its modes are truly complex.
    """
    base = box_body("base", (1.6, 0.5, 0.7), (0.05, 0.25, -0.02), 3500.0)
    head = box_body("head", (0.6, 0.5, 0.5), (-0.4, 0.75, 0.05), 3000.0)
    angle = np.deg2rad(20.0)
    tilted = np.array(
        [[np.cos(angle), 0.0, -np.sin(angle)], [0.0, 1.0, 0.0], [np.sin(angle), 0.0, np.cos(angle)]]
    )
    rng = np.random.default_rng(7)
    mounts = []
    for i, (x, z) in enumerate([(-0.75, 0.3), (-0.7, -0.32), (0.72, 0.31), (0.78, -0.3)]):
        k = np.array([4e5, 1.1e6, 6e5]) * rng.uniform(0.8, 1.25, 3)
        b = damping_scale * np.array([900.0, 3000.0, 1200.0]) * rng.uniform(0.5, 2.0, 3)
        axes = tilted if i % 2 else np.eye(3)
        mounts.append(ElasticElement(f"M{i + 1}", 0, None, (x, 0.0, z), axes, k, b))
    joints = [
        ElasticElement(f"J{i}", 0, 1, (x, 0.5, z), stiffness=[joint_stiffness] * 3)
        for i, (x, z) in enumerate([(-0.65, 0.2), (-0.65, -0.2), (-0.15, 0.2), (-0.15, -0.2)])
    ]
    return Model((base, head), tuple(mounts + joints))


def joined_and_merged(joint_stiffness: float, mount_stiffness: float = 1e5) -> tuple[Model, Model]:
    """:func:`two_bodies_on_mounts` with soft mounts, and the same mounts under one body.

    Each mount's stiffness is scaled so that its largest axis is ``mount_stiffness`` [N/m]:
    the joined machine's suspension modes then differ from the merged body's by about
    mount_stiffness / joint_stiffness.
    """
    from dataclasses import replace

    joined = two_bodies_on_mounts(joint_stiffness=joint_stiffness)
    soft = tuple(
        replace(e, stiffness=e.stiffness * mount_stiffness / e.stiffness.max()) if e.is_mount else e
        for e in joined.elements
    )
    joined = replace(joined, elements=soft)
    merged = Model((combine_bodies("m", list(joined.bodies)),), joined.mounts)
    return joined, merged
