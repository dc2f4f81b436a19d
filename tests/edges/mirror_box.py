"""A box with one mirror plane (z → −z), and a brute force that shares no code with `solve`.

The box's centre of gravity is off-centre in x only, so the plane z = 0 through it is the one
mirror; M1/M2 and M3/M4 are mirror images. Each variant below breaks the mirror in one way
that only one check of `group_symmetries` can see.

The brute force evaluates every design by `mountopt.analyze` of the problem with that design
written in (the direct path of DESIGN §5: scipy eigh, a linear solve for the statics, a
response per frequency), not through the batched engine, bounds or symmetry of the search.
"""

from __future__ import annotations

import copy
import itertools

import mountopt
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine

MASS = 600.0
SIZE = (1.4, 0.7, 0.9)
POSITIONS = {"M1": (0.6, 0.0, 0.4), "M2": (0.6, 0.0, -0.4), "M3": (-0.6, 0.0, 0.4),
             "M4": (-0.6, 0.0, -0.4)}  # fmt: skip


TYPES = {  # stiffness along local x, y, z [N/m], damping [N s/m], load range [N]
    "soft": ([1.0e5, 2.0e5, 1.2e5], [150.0, 400.0, 150.0], [300.0, 1720.0]),
    "medium": ([2.0e5, 4.0e5, 2.4e5], [250.0, 700.0, 250.0], [1790.0, 4000.0]),
    "hard": ([4.0e5, 8.0e5, 4.8e5], [400.0, 1100.0, 400.0], [2100.0, 6000.0]),
}


def catalog() -> Catalog:
    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "source": "test"}
        for n, (k, b, r) in TYPES.items()
    ]
    return Catalog.from_data([("mirror.toml", {"family": "T", "types": entries})])


def box_dict(types=tuple(TYPES)) -> dict:
    return box_machine(
        "mirror box",
        MASS,
        [0.12, 0.45, 0.0],
        POSITIONS,
        size=SIZE,
        types=types,
        force={"at": [0.3, 0.7, 0.0], "direction": [0.2, 1.0, 0.0]},
        design={"isolation_ratio": 1.4142135623730951, "objective": "transmissibility"},
    )


def problem(data: dict):
    return load_problem_dict(data, catalog=catalog())


def brute_force(data: dict) -> tuple[float, dict[str, str] | None] | None:
    """Best feasible (objective, types) over every design, by analyze of each; None if none.

    The types are None when another design ties with the best (relative 1e-9).
    """
    free = [m for m in data["mounts"] if "types" in m]
    values: list[tuple[float, dict[str, str]]] = []
    for choice in itertools.product(*(m["types"] for m in free)):
        one = copy.deepcopy(data)
        chosen = dict(zip((m["name"] for m in free), choice, strict=True))
        for mount in one["mounts"]:
            if mount["name"] in chosen:
                mount["type"] = chosen[mount["name"]]
                mount["types"] = [mount["type"]]
        result = mountopt.analyze(problem(one))
        loads_ok = all(
            m.load_range_n is None or m.load_range_n[0] <= m.static_load_n <= m.load_range_n[1]
            for m in result.mounts
        )
        if not (result.isolation.ok and loads_ok):
            continue
        values.append((result.transmissibility, chosen))
    if not values:
        return None
    values.sort(key=lambda v: v[0])
    if len(values) > 1 and values[1][0] <= values[0][0] * (1.0 + 1e-9):
        return values[0][0], None
    return values[0]
