"""Small problems for the optimiser tests, written as dicts with an in-memory catalogue."""

from __future__ import annotations

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict

TYPES = {
    "soft": ([1.0e5, 2.0e5, 1.2e5], [150.0, 400.0, 150.0], [300.0, 2500.0], 10.0),
    "medium": ([2.0e5, 4.0e5, 2.4e5], [250.0, 700.0, 250.0], [800.0, 4000.0], 12.0),
    "hard": ([4.0e5, 8.0e5, 4.8e5], [400.0, 1100.0, 400.0], [1500.0, 6000.0], 15.0),
}


def catalog(types=TYPES) -> Catalog:
    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "price": p, "source": "test"}
        for n, (k, b, r, p) in types.items()
    ]
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def box_problem(
    x0: float = 0.12,
    speed=(25.0, 60.0),
    ratio: float = 1.4142135623730951,
    candidates=("soft", "medium", "hard"),
    pairs=(),
    z0: float = 0.03,
    objective: str = "transmissibility",
    types=TYPES,
):
    """A 600 kg box on four mounts, centre of gravity off-centre by (x0, z0)."""
    mass = 600.0
    ax, ay, az = 1.4, 0.7, 0.9
    inertia = [
        [mass / 12 * (ay**2 + az**2), 0, 0],
        [0, mass / 12 * (ax**2 + az**2), 0],
        [0, 0, mass / 12 * (ax**2 + ay**2)],
    ]
    mounts = [
        {
            "name": f"M{i + 1}",
            "body": "box",
            "at": [sx * 0.6, 0.0, sz * 0.4],
            "types": list(candidates),
        }
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    data = {
        "name": "box",
        "bodies": [{"name": "box", "mass": mass, "cog": [x0, 0.45, z0], "inertia": inertia}],
        "mounts": mounts,
        "analysis": {"points": 11},
        "excitations": [
            {
                "name": "f",
                "body": "box",
                "at": [0.3, 0.7, 0.1],
                "direction": [0.2, 1.0, 0.1],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": list(speed)},
        "design": {
            "isolation_ratio": ratio,
            "pairs": [list(p) for p in pairs],
            "objective": objective,
        },
    }
    return load_problem_dict(data, catalog=catalog(types))


def _box_inertia(mass, size):
    ax, ay, az = size
    return [
        [mass / 12 * (ay**2 + az**2), 0, 0],
        [0, mass / 12 * (ax**2 + az**2), 0],
        [0, 0, mass / 12 * (ax**2 + ay**2)],
    ]


def symmetric_data(two_bodies: bool = False) -> dict:
    """A machine mirror-symmetric about x = 0 and z = 0 (four free mounts, 81 designs).

    With ``two_bodies`` a 200 kg head sits on the 600 kg base through two joints at x = ±0.5.
    Returned as a dict: tests break one symmetry at a time and load it with :func:`load`.
    """
    bodies = [
        {
            "name": "base",
            "mass": 600.0,
            "cog": [0.0, 0.45, 0.0],
            "inertia": _box_inertia(600.0, (1.4, 0.7, 0.9)),
        }
    ]
    joints = []
    if two_bodies:
        bodies.append(
            {
                "name": "head",
                "mass": 200.0,
                "cog": [0.0, 1.0, 0.0],
                "inertia": _box_inertia(200.0, (1.0, 0.4, 0.6)),
            }
        )
        joints = [
            {
                "name": f"J{i}",
                "bodies": ["base", "head"],
                "at": [x, 0.8, 0.0],
                "stiffness": [5.0e7, 1.0e8, 5.0e7],
                "damping": [800.0, 800.0, 800.0],
                "rotational_stiffness": [2.0e4, 2.0e4, 2.0e4],
            }
            for i, x in enumerate((0.5, -0.5))
        ]
    mounts = [
        {
            "name": f"M{i + 1}",
            "body": "base",
            "at": [sx * 0.6, 0.0, sz * 0.4],
            "types": ["soft", "medium", "hard"],
        }
        for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])
    ]
    top = "head" if two_bodies else "base"
    return {
        "name": "symmetric",
        "bodies": bodies,
        "joints": joints,
        "mounts": mounts,
        "analysis": {"points": 11},
        "excitations": [
            {
                "name": "f",
                "body": top,
                "at": [0.0, 1.2, 0.0],
                "direction": [0.0, 1.0, 0.0],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": [25.0, 60.0]},
        "design": {"isolation_ratio": 1.4142135623730951, "objective": "transmissibility"},
    }


def load(data: dict, types=TYPES):
    return load_problem_dict(data, catalog=catalog(types))


def row_data(n_mounts: int = 8, x0: float = 0.17, candidates=("soft", "medium", "hard")) -> dict:
    """A 1200 kg machine on two rows of mounts (n_mounts even), centre of gravity off by x0."""
    mass = 1200.0
    xs = [-0.9 + 1.8 * i / (n_mounts // 2 - 1) for i in range(n_mounts // 2)]
    mounts = [
        {"name": f"M{2 * i + j + 1}", "body": "m", "at": [x, 0.0, z], "types": list(candidates)}
        for i, x in enumerate(xs)
        for j, z in enumerate((-0.45, 0.45))
    ]
    return {
        "name": f"row of {n_mounts}",
        "bodies": [
            {
                "name": "m",
                "mass": mass,
                "cog": [x0, 0.5, 0.02],
                "inertia": _box_inertia(mass, (2.0, 0.8, 1.0)),
            }
        ],
        "mounts": mounts,
        "analysis": {"points": 11},
        "excitations": [
            {
                "name": "f",
                "body": "m",
                "at": [0.4, 1.0, 0.1],
                "direction": [0.1, 1.0, 0.0],
                "amplitude": 100.0,
            }
        ],
        "operation": {"speed_range": [22.0, 60.0]},
        "design": {"isolation_ratio": 1.4142135623730951, "objective": "cost"},
    }
