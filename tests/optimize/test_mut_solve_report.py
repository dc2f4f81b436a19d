"""What ``solve`` reports about its type search at fixed positions (issue 19).

Written for mutants no solve test killed: a time-limited search that stops holding a seeded
design reported with no status, the search's feasible count dropped from ``search``, the
mirror guard comparing a design with itself, and the decoupling objective reported as
1 − decoupling.

References: the plain per-design evaluation of ``plain_reference`` (no mountopt code) for
feasibility, loads and prices; the numpy kernel design by design (``reference.evaluate``) for
the decoupling, maximised by enumeration; the catalogue prices of ``small_problems.TYPES``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import mountopt.optimize.discrete as discrete
from mountopt.optimize import solve

from .plain_reference import BoxCase, evaluate, every_design
from .reference import enumerate_designs
from .small_problems import TYPES, box_problem, load, row_data


def _row_case(n_mounts: int, x0: float = 0.17) -> BoxCase:
    """The numbers of ``small_problems.row_data(n_mounts, x0)`` for the plain reference."""
    xs = [-0.9 + 1.8 * i / (n_mounts // 2 - 1) for i in range(n_mounts // 2)]
    points = tuple((x, 0.0, z) for x in xs for z in (-0.45, 0.45))
    return BoxCase(x0=x0, z0=0.02, speed=(22.0, 60.0), mass=1200.0, size=(2.0, 0.8, 1.0),
                   height=0.5, points=points, force_at=(0.4, 1.0, 0.1),
                   direction=(0.1, 1.0, 0.0))  # fmt: skip


def test_a_search_stopped_by_its_time_limit_with_a_seeded_design_is_feasible_not_optimal():
    # Ten mounts of three types: 3¹⁰ = 59 049 designs, above incumbent.SEED_ABOVE, so the
    # search starts from seeded feasible designs. A limit of 0 s stops it before its first
    # batch (nothing evaluated): the answer is the best seed, a verified design whose
    # optimality is not proven — status "feasible" (DESIGN §8), never "optimal" or empty.
    problem = load(row_data(10))
    result = solve(problem, time_limit=0.0)
    assert result.search["evaluated"] == 0  # the limit struck before any batch
    assert result.status == "feasible"
    assert result.to_dict()["status"] == "feasible"
    assert "time limit reached" in result.message and "not proven" in result.message
    # docs/cli.md: `proven` is false where a status rests on a time limit, and
    # `search.assumed` lists it
    assert result.search["proven"] is False
    assert result.search["assumed"] == [
        "time limit reached: the search stopped before it was exhaustive"
    ]
    types = tuple(m.type for m in result.mounts)
    plain = evaluate(_row_case(10), types)
    assert plain.feasible  # isolation and every load rating, written out without mountopt
    # The cost objective is a sum of catalogue prices: exact in binary (integers).
    assert result.objective == sum(TYPES[t][3] for t in types) == plain.cost


def test_search_statistics_count_the_box_designs_as_the_plain_enumeration_does():
    # The off-centre box (81 designs, no mirror symmetry): every design is either evaluated
    # or cut by a bound, and a sound bound cuts only designs that cannot win. The feasible
    # designs found are therefore at most the plain enumeration's feasible count and at least
    # that count less the cut designs; the counts are integers, so equality is exact.
    plain = every_design(BoxCase())
    plain_feasible = sum(d.feasible for d in plain)
    assert 0 < plain_feasible < len(plain)  # the case discriminates
    for objective in ("transmissibility", "cost"):
        stats = solve(box_problem(objective=objective)).search
        assert stats["designs"] == len(plain) == 81
        assert stats["mirror_images_skipped"] == 0  # off-centre: no mirror is found
        assert stats["evaluated"] + stats["pruned"] == stats["designs"]
        assert isinstance(stats["feasible"], int)
        assert plain_feasible - stats["pruned"] <= stats["feasible"] <= plain_feasible


def test_the_decoupling_objective_reports_the_largest_worst_decoupling_of_the_enumeration():
    # "decoupling" maximises decoupling.worst_decoupling (docs/problem-file.md). The kernel
    # analyses each of the 81 designs of the off-centre box; solve's objective is the largest
    # value over the feasible ones, and that of the chosen design and of the design as
    # written. Same kernel computation on the same design: 1e-12 relative is rounding only.
    problem = box_problem(objective="decoupling")
    rows = list(enumerate_designs(problem))
    values = {tuple(d.values()): v["decoupling"] for d, v in rows if v["feasible"]}
    best = max(values.values())
    assert 0.5 < best < 1.0  # so 1 − best differs from best
    result = solve(problem)
    assert result.status == "optimal"
    assert result.objective == pytest.approx(best, rel=1e-12, abs=0.0)
    chosen = tuple(m.type for m in result.mounts)
    assert values[chosen] == pytest.approx(best, rel=1e-12, abs=0.0)
    as_written = {m.name: problem.mount_properties(m.name).name for m in problem.mounts}
    written = next(v["decoupling"] for d, v in rows if d == as_written)
    assert result.objective_as_written == pytest.approx(written, rel=1e-12, abs=0.0)
    assert result.message.startswith(f"decoupling = {best:.4g}")


def test_a_false_mirror_from_the_symmetry_finder_is_caught_and_the_search_redone(monkeypatch):
    # The guard of solve: a design and its mirror images must agree, else the search is run
    # again without symmetry. The symmetry finder is made to report a false mirror (front
    # row ↔ back row, x → −x) on a row machine whose centre of gravity is 0.17 m off in −x:
    # the cheapest design puts the harder mounts under the heavy end (M1, M2), and its image
    # breaks the load ratings. The search that skips images keeps only the lexicographically
    # smaller design of each pair, so it never sees that one and finds a dearer design (47
    # against 44). The guard must notice, redo the search without mirror skipping, and
    # return the plain enumeration's cheapest feasible design.
    problem = load(row_data(4, x0=-0.17))
    monkeypatch.setattr(discrete, "group_symmetries", lambda *a, **k: [np.array([2, 3, 0, 1])])
    said: list[str] = []
    result = solve(problem, progress=said.append)
    plain = [evaluate(_row_case(4, x0=-0.17), t) for t in itertools.product(TYPES, repeat=4)]
    cheapest = min(d.cost for d in plain if d.feasible)
    assert result.objective == cheapest  # sums of integer prices: exact
    assert result.status == "optimal"
    assert any(m.startswith("mirror check failed") for m in said)
    assert result.search["mirror_images_skipped"] == 0  # the answer is the redone search's
    assert evaluate(_row_case(4, x0=-0.17), tuple(m.type for m in result.mounts)).feasible
