"""One builder of box machines: the instances built through it equal those built before it.

``tests/edges/box_machines_before.json`` holds the problem data (and, for builders that load
the problem, the loaded problem's ``to_dict`` without its catalogues) that the near-copies in
``benchmarks/instances.py``, ``tests/optimize/small_problems.py``, ``tests/edges/mirror_box.py``
and ``benchmarks/bench_solve.py`` built before they called
:func:`mountopt.model.machines.box_machine` (written at commit 788db0b). Equal dicts, exactly:
the instances, and so every test and benchmark figure on them, are unchanged.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from mountopt.model.edit import problem_from_dict, problem_to_dict
from mountopt.model.machines import box_inertia, box_machine, corner_points, four_joints

from ..optimize import small_problems as sp
from . import mirror_box as mb

ROOT = Path(__file__).resolve().parents[2]
BEFORE = json.loads((Path(__file__).with_name("box_machines_before.json")).read_text())


def _instances():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import instances as ins
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return ins


def _plain(problem) -> dict:
    data = problem_to_dict(problem)
    data.pop("catalogs", None)
    return data


def _built() -> dict:
    ins = _instances()
    out = {}
    for args in [(), (7, 5), (6, 10, False), (8, 10), (4, 3, True, "cost")]:
        out[f"single_body{args}"] = ins.single_body(*args)
    out["single_body(5, 4, True, 'transmissibility', 0.1)"] = ins.single_body(
        5, 4, True, "transmissibility", 0.1
    )
    for args in [(), (6, 10), (4, 3)]:
        out[f"genset{args}"] = ins.genset(*args)
    out["box_problem()"] = _plain(sp.box_problem())
    out["box_problem(x0=0.0,z0=0.0,pairs)"] = _plain(
        sp.box_problem(
            x0=0.0,
            z0=0.0,
            pairs=[("M1", "M2")],
            speed=(10, 30),
            ratio=2.0,
            candidates=("soft", "hard"),
            objective="cost",
        )
    )
    out["symmetric_data()"] = sp.symmetric_data()
    out["symmetric_data(True)"] = sp.symmetric_data(True)
    out["row_data()"] = sp.row_data()
    out["row_data(6,0.0)"] = sp.row_data(6, 0.0, ("soft",))
    out["mirror box_dict()"] = mb.box_dict()
    out["mirror box_dict(soft,hard)"] = mb.box_dict(("soft", "hard"))
    return out


def test_every_instance_equals_the_one_built_before_the_shared_builder():
    built = json.loads(json.dumps(_built(), sort_keys=True))  # tuples → lists, as stored
    before = {k: v for k, v in BEFORE.items() if not k.startswith("bench_solve")}
    assert set(built) == set(before)
    for key in before:
        assert built[key] == before[key], key


@pytest.mark.parametrize("n_mounts", [4, 6, 8])
def test_the_builder_gives_bench_solves_instances(n_mounts):
    """bench_solve.py builds its own 1800 kg machine (another engineer edits that file now):
    the builder gives the same problem, so it can call it."""
    import itertools

    import numpy as np

    xs = np.linspace(-0.9, 0.9, n_mounts // 2)
    points = {
        f"M{i}": [float(x), 0.0, z] for i, (x, z) in enumerate(itertools.product(xs, (-0.45, 0.45)))
    }
    mass = 1800.0
    data = box_machine(
        f"bench {n_mounts}",
        mass,
        [0.13, 0.5, 0.0],
        points,
        inertia=[[mass * 0.12, 0, 0], [0, mass * 0.3, 0], [0, 0, mass * 0.25]],
        body="m",
        types=[f"T{t}" for t in range(10)],
        force={"at": [0.4, 1.0, 0.0]},
        speed_range=(22.0, 60.0),
        design={"objective": "cost", "isolation_ratio": 2.0},
    )
    data["catalogs"] = [sp.catalog({f"T{t}": sp.TYPES["soft"] for t in range(10)})]
    # the catalogue is not compared (``_plain`` drops it): the machine is
    got = json.loads(json.dumps(_plain(problem_from_dict(data))))
    assert got == BEFORE[f"bench_solve.problem({n_mounts})"]


def test_box_inertia_is_the_homogeneous_box():
    """m/12 (b² + c²) on the diagonal: a 12 kg cube of 1 m has 2 kg m² about each axis."""
    assert box_inertia(12.0, (1.0, 1.0, 1.0)) == [[2.0, 0, 0], [0, 2.0, 0], [0, 0, 2.0]]
    assert box_inertia(12.0, (1.0, 2.0, 3.0))[0][0] == pytest.approx(13.0, rel=1e-15)


def test_corner_points_and_one_of_size_or_inertia():
    assert corner_points(0.6, 0.4) == {
        "M1": [0.6, 0.0, 0.4],
        "M2": [0.6, 0.0, -0.4],
        "M3": [-0.6, 0.0, 0.4],
        "M4": [-0.6, 0.0, -0.4],
    }
    with pytest.raises(ValueError, match="exactly one of size and inertia"):
        box_machine("x", 1.0, [0, 0, 0], {}, size=(1, 1, 1), inertia=[[1, 0, 0]] * 3)
    with pytest.raises(ValueError, match="exactly one of size and inertia"):
        box_machine("x", 1.0, [0, 0, 0], {})


def test_four_joints_are_the_gensets_as_stored_and_take_two_by_two_corners():
    """The genset's joints as stored before the helper (equal dicts), x-major corner order."""
    stored = BEFORE["genset()"][0]["joints"]
    assert four_joints(("engine", "frame"), (-0.5, 0.6), (-0.3, 0.3), 0.35) == stored
    soft = four_joints(
        ("a", "b"), (1.0, 2.0), (3.0, 4.0), 0.5, stiffness=7.0, rotational_stiffness=9.0
    )
    assert [j["at"] for j in soft] == [
        [1.0, 0.5, 3.0],
        [1.0, 0.5, 4.0],
        [2.0, 0.5, 3.0],
        [2.0, 0.5, 4.0],
    ]
    assert [j["name"] for j in soft] == ["J1", "J2", "J3", "J4"]
    assert all(
        j["stiffness"] == [7.0] * 3
        and j["rotational_stiffness"] == [9.0] * 3
        and j["bodies"] == ["a", "b"]
        for j in soft
    )
    with pytest.raises(ValueError, match="two x and two z"):
        four_joints(("a", "b"), (1.0,), (3.0, 4.0), 0.5)


def test_a_box_machine_loads_with_a_shipped_catalogue_and_analyses():
    data = box_machine(
        "press",
        900.0,
        [0.1, 0.5, 0.0],
        corner_points(0.6, 0.4),
        size=[1.4, 0.9, 0.9],
        types=["ES 1x50", "ES 2x50"],
        speed_range=[20.0, 40.0],
    )
    data["catalogs"] = ["es"]
    for mount in data["mounts"]:
        mount["type"] = "ES 2x50"
    import mountopt

    result = mountopt.analyze(problem_from_dict(data))
    weight = sum(m.static_load_n for m in result.mounts)
    assert weight == pytest.approx(900.0 * 9.80665, rel=1e-9)  # vertical mounts carry it
