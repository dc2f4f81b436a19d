"""Small problems for the optimiser tests: box machines (:mod:`mountopt.model.machines`) with
an in-memory catalogue."""

from __future__ import annotations

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_inertia, box_machine, corner_points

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


def medium_table_entry() -> dict:
    """A catalogue entry "medium-table": medium's static stiffness and rating, with a frequency
    table whose stiffness rises to 1.3× at 50 Hz and 1.6× at 100 Hz (loss factor 0.1 to 0.2)."""
    k, _, load_range, _ = TYPES["medium"]
    return {
        "name": "medium-table",
        "stiffness": k,
        "load_range": load_range,
        "frequency_table": {
            "frequency_hz": [0.0, 50.0, 100.0],
            "stiffness": [k, [1.3 * v for v in k], [1.6 * v for v in k]],
            "loss_factor": [[0.1] * 3, [0.15] * 3, [0.2] * 3],
        },
        "source": "test",
    }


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
    data = box_machine(
        "box",
        600.0,
        [x0, 0.45, z0],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=candidates,
        force={"at": [0.3, 0.7, 0.1], "direction": [0.2, 1.0, 0.1]},
        speed_range=speed,
        design={
            "isolation_ratio": ratio,
            "pairs": [list(p) for p in pairs],
            "objective": objective,
        },
    )
    return load_problem_dict(data, catalog=catalog(types))


def random_ranges(rng) -> list[dict]:
    """2–3 operating ranges (``[[operation.ranges]]`` tables) of 5–52 Hz at random speeds,
    each 1.05–1.3 wide, with orders 1 and one of 0.5, 1 or 2, drawn from ``rng``."""
    ranges = []
    for r in range(int(rng.integers(2, 4))):
        lo = float(rng.uniform(5.0, 40.0))
        ranges.append(
            {
                "name": f"r{r}",
                "speed_range": [lo, lo * float(rng.uniform(1.05, 1.3))],
                "orders": sorted({1.0, float(rng.choice([0.5, 1.0, 2.0]))}),
            }
        )
    return ranges


def symmetric_data(two_bodies: bool = False) -> dict:
    """A machine mirror-symmetric about x = 0 and z = 0 (four free mounts, 81 designs).

    With ``two_bodies`` a 200 kg head sits on the 600 kg base through two joints at x = ±0.5.
    Returned as a dict: tests break one symmetry at a time and load it with :func:`load`.
    """
    data = box_machine(
        "symmetric",
        600.0,
        [0.0, 0.45, 0.0],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        body="base",
        types=("soft", "medium", "hard"),
        force={"at": [0.0, 1.2, 0.0]},
        design={"isolation_ratio": 1.4142135623730951, "objective": "transmissibility"},
    )
    data["joints"] = []
    if two_bodies:
        data["bodies"].append(
            {
                "name": "head",
                "mass": 200.0,
                "cog": [0.0, 1.0, 0.0],
                "inertia": box_inertia(200.0, (1.0, 0.4, 0.6)),
            }
        )
        data["joints"] = [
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
        data["excitations"][0]["body"] = "head"
    return data


def load(data: dict, types=TYPES):
    return load_problem_dict(data, catalog=catalog(types))


def row_data(n_mounts: int = 8, x0: float = 0.17, candidates=("soft", "medium", "hard")) -> dict:
    """A 1200 kg machine on two rows of mounts (n_mounts even), centre of gravity off by x0."""
    xs = [-0.9 + 1.8 * i / (n_mounts // 2 - 1) for i in range(n_mounts // 2)]
    points = {
        f"M{2 * i + j + 1}": [x, 0.0, z]
        for i, x in enumerate(xs)
        for j, z in enumerate((-0.45, 0.45))
    }
    return box_machine(
        f"row of {n_mounts}",
        1200.0,
        [x0, 0.5, 0.02],
        points,
        size=(2.0, 0.8, 1.0),
        body="m",
        types=candidates,
        force={"at": [0.4, 1.0, 0.1], "direction": [0.1, 1.0, 0.0]},
        speed_range=(22.0, 60.0),
        design={"isolation_ratio": 1.4142135623730951, "objective": "cost"},
    )


def soft_joint_problem():
    """The two-body symmetric machine on soft joints (2e6 N/m on every axis) under its 200 kg
    head: an internal mode near 30 Hz lies in the isolation window whatever the mounts."""
    data = symmetric_data(two_bodies=True)
    for joint in data["joints"]:
        joint["stiffness"] = [2.0e6, 2.0e6, 2.0e6]
    return load(data)
