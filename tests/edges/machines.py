"""Asymmetric machines for the edge tests, as problem dicts (the public input of the product).

Every test here is meant to fail for a plausible one-line bug, so the machines avoid every
symmetry that makes a term vanish: the centre of gravity is off-centre in both horizontal
directions and raised, the inertia tensor has products of inertia, the mounts are unequal,
unevenly placed and two of them are inclined by 30° (their load axis is not vertical).
"""

from __future__ import annotations

import numpy as np

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict

MASS = 800.0  # kg
COG = (0.17, 0.62, -0.09)  # m: off-centre in x and z, raised above the mounts (y vertical)
#: Inertia about the centre of gravity with products of inertia, kg m² (symmetric, positive
#: definite, principal moments satisfy the triangle inequality).
INERTIA = ((120.0, -14.0, 9.0), (-14.0, 180.0, 11.0), (9.0, 11.0, 150.0))
INCLINATION = np.deg2rad(30.0)


def inclined_axes(angle: float, about: str) -> list[list[float]]:
    """Rows = local x, y, z of a mount tilted by ``angle`` about global z or x [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    if about == "z":  # load axis y tilted towards -x
        rows = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]
    else:  # about x: load axis y tilted towards +z
        rows = [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]
    return [[float(v) for v in row] for row in rows]


#: name, position [m], local axes (None = global), stiffness along local x, y, z [N/m]
MOUNTS = (
    ("M1", (0.71, 0.0, 0.38), inclined_axes(INCLINATION, "z"), (3.1e5, 9.0e5, 4.2e5)),
    ("M2", (0.64, 0.0, -0.41), None, (2.6e5, 7.5e5, 3.3e5)),
    ("M3", (-0.58, 0.0, 0.35), inclined_axes(-INCLINATION, "x"), (3.8e5, 1.1e6, 2.9e5)),
    ("M4", (-0.69, 0.0, -0.33), None, (2.2e5, 6.4e5, 3.6e5)),
)

TYPES = {
    "soft": ([1.0e5, 2.0e5, 1.2e5], [150.0, 400.0, 150.0], [300.0, 2500.0]),
    "hard": ([4.0e5, 8.0e5, 4.8e5], [400.0, 1100.0, 400.0], [1500.0, 6000.0]),
}


def catalog() -> Catalog:
    """An in-memory catalogue of two types."""
    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "source": "test"}
        for n, (k, b, r) in TYPES.items()
    ]
    return Catalog.from_data([("edges.toml", {"family": "E", "types": entries})])


def machine_dict(
    speed_range: tuple[float, float] | None = (30.0, 60.0),
    isolation_ratio: float = 2.0,
    mounts=MOUNTS,
    rotational_stiffness: float | None = None,
) -> dict:
    """The asymmetric machine on explicit mounts, as a problem dict."""
    data: dict = {
        "name": "edges",
        "bodies": [
            {
                "name": "frame",
                "mass": MASS,
                "cog": list(COG),
                "inertia": [list(row) for row in INERTIA],
            }
        ],
        "mounts": [],
        "analysis": {"points": 5, "band": [1.0, 80.0]},
        "excitations": [
            {
                "name": "f",
                "body": "frame",
                "at": [0.3, 0.9, 0.1],
                "direction": [0.2, 1.0, 0.1],
                "amplitude": 100.0,
            }
        ],
        "design": {"isolation_ratio": isolation_ratio},
    }
    for name, at, axes, k in mounts:
        mount = {
            "name": name,
            "body": "frame",
            "at": list(at),
            "stiffness": list(k),
            "damping": [0.002 * v for v in k],
        }
        if axes is not None:
            mount["axes"] = axes
        if rotational_stiffness is not None:
            mount["rotational_stiffness"] = [rotational_stiffness] * 3
        data["mounts"].append(mount)
    if speed_range is not None:
        data["operation"] = {"speed_range": list(speed_range)}
    return data


def machine(**kwargs):
    """The machine as a validated problem."""
    return load_problem_dict(machine_dict(**kwargs))


def typed_machine(types: tuple[str, ...], **kwargs):
    """The machine with catalogue types (one candidate per mount: a single design)."""
    data = machine_dict(**kwargs)
    for mount, name in zip(data["mounts"], types, strict=True):
        del mount["stiffness"], mount["damping"]
        mount["type"] = name
        mount["types"] = [name]
    return load_problem_dict(data, catalog=catalog())
