"""solve, sweep, pareto_front and tolerance_study from Python, each against a second route.

solve → the CLI's JSON; sweep → the CLI's result file; pareto_front → a brute-force filter;
tolerance_study → the same stiffness samples re-analysed one by one with
``with_stiffness_scale`` and ``analyze`` (the numpy kernel, not the batched sweep kernel).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import mountopt

from ..sweep.test_pareto import brute_force
from .conftest import LATHE_SELECT, cli_json


@pytest.fixture(scope="module")
def table(lathe_select) -> pd.DataFrame:
    return mountopt.sweep(lathe_select)


def test_solve_from_python_equals_the_cli_json(lathe_select):
    result = mountopt.solve(lathe_select)
    assert isinstance(result, mountopt.SolveResult)
    assert result.status == "optimal"
    document = cli_json("solve", LATHE_SELECT)
    assert result.to_dict() == document  # the wall time is not in the document
    assert "seconds" in result.search
    assert result.objective == document["objective"]
    assert [m.type for m in result.mounts] == [m["type"] for m in document["mounts"]]


def test_solve_optimum_is_the_best_feasible_sweep_row(lathe_select, table):
    """Brute force: the optimal design is the feasible row of least objective."""
    result = mountopt.solve(lathe_select)
    best = table[table["feasible"]].sort_values("objective").iloc[0]
    assert result.objective == pytest.approx(best["objective"], rel=1e-9)  # batched vs kernel
    assert {m.name: m.type for m in result.mounts} == {m: best[m] for m in ("M1", "M2", "M3", "M4")}


def test_sweep_from_python_equals_the_cli_file(lathe_select, table, tmp_path):
    out = tmp_path / "lathe.csv"
    cli_json("sweep", LATHE_SELECT, "--out", out, "--quiet")
    from_file = pd.read_csv(out)
    assert list(from_file.columns) == list(table.columns)
    types = {m: str for m in ("M1", "M2", "M3", "M4")}  # categorical in memory, text in CSV
    pd.testing.assert_frame_equal(
        from_file.astype(types), table.astype(types), check_dtype=False, rtol=1e-12
    )  # CSV keeps 17 significant digits


def test_sweep_without_out_gives_the_front(lathe_select, table):
    objectives = ["transmissibility", "deflection_max_m"]
    swept = mountopt.sweep(lathe_select, pareto=objectives)
    front = mountopt.pareto_front(table, objectives)
    assert swept.attrs["pareto"] == front["design"].tolist()


def test_pareto_front_equals_brute_force(table):
    objectives = ["transmissibility", "isolation_ratio", "deflection_max_m"]
    front = mountopt.pareto_front(table, objectives)
    feasible = table[table["feasible"]]
    expected = feasible["design"][brute_force(feasible[objectives].to_numpy(float))]
    assert sorted(front["design"]) == sorted(expected)
    assert front["feasible"].all()
    assert list(front.columns) == list(table.columns)


def test_tolerance_study_equals_the_samples_analysed_one_by_one(lathe_select, table):
    """Re-draw the study's samples and analyse each with with_stiffness_scale.

    Worst objective to 1e-9 relative: the batched sweep kernel and ``analyze`` solve the same
    nonlinear operating point and modal sums in different orders (measured: 2e-11).
    """
    front = mountopt.pareto_front(table, ["transmissibility", "deflection_max_m"])
    rows = front.iloc[[0, len(front) - 1]]
    tolerance, samples, seed = 0.5, 6, 3
    study = mountopt.tolerance_study(lathe_select, rows, tolerance, samples, seed)
    assert list(study["design"]) == list(rows["design"])
    names = [m.name for m in lathe_select.mounts]
    draws = np.random.default_rng(seed).uniform(
        1 - tolerance, 1 + tolerance, size=(len(rows) * samples, len(names))
    )
    shares = []
    for i, (_, row) in enumerate(rows.iterrows()):
        design = lathe_select.with_types({m: row[m] for m in names})
        worst, feasible = 0.0, []
        for j in range(samples):
            factors = dict(zip(names, draws[i * samples + j], strict=True))
            sample = design.with_stiffness_scale(factors)
            result = mountopt.analyze(sample)
            worst = max(worst, result.transmissibility)
            feasible.append(all(c.ok for c in result.design_checks))
        assert study["worst_objective"].iloc[i] == pytest.approx(worst, rel=1e-9)
        assert study["feasible_share"].iloc[i] == np.mean(feasible)
        assert study["objective"].iloc[i] == pytest.approx(row["objective"], rel=1e-12)
        shares.append(np.mean(feasible))
    assert min(shares) < 1.0  # the tolerance reaches a constraint: the share is exercised


def test_tolerance_study_takes_ids_and_assignments(lathe_select, table):
    row = table[table["feasible"]].iloc[0]
    by_row = mountopt.tolerance_study(lathe_select, table.loc[[row.name]], 0.1, 5, 1)
    by_id = mountopt.tolerance_study(lathe_select, [int(row["design"])], 0.1, 5, 1)
    types = {"M1": row["M1"], "M2": row["M2"]}  # M3 and M4 follow their mirror pairs
    by_types = mountopt.tolerance_study(lathe_select, [types], 0.1, 5, 1)
    pd.testing.assert_frame_equal(by_row, by_id)
    pd.testing.assert_frame_equal(by_row, by_types)
    with pytest.raises(ValueError, match="paired"):
        mountopt.tolerance_study(lathe_select, [{"M1": "ES 1x50", "M4": "ES 2x50"}], 0.1, 5, 1)
    with pytest.raises(ValueError, match="not a candidate"):
        mountopt.tolerance_study(lathe_select, [{"M1": "ES 9x50"}], 0.1, 5, 1)
    with pytest.raises(ValueError, match="outside the design space"):
        mountopt.tolerance_study(lathe_select, [64], 0.1, 5, 1)
    with pytest.raises(ValueError, match="tolerance"):
        mountopt.tolerance_study(lathe_select, [0], 1.5, 5, 1)


def test_sweep_and_solve_honour_stiffness_scale(lathe_select):
    """A scaled mount is scaled in every route: the sweep's rows and solve's optimum equal
    ``analyze`` of the same design (numpy kernel), and differ from the unscaled problem."""
    scaled = lathe_select.with_stiffness_scale({"M1": 1.25, "M4": 1.25, "M2": 0.8, "M3": 0.8})
    table = mountopt.sweep(scaled)
    plain = mountopt.sweep(lathe_select)
    for _, row in table.iloc[[0, 21, 63]].iterrows():
        types = {m: row[m] for m in ("M1", "M2", "M3", "M4")}
        result = mountopt.analyze(scaled.with_types(types))
        assert row["transmissibility"] == pytest.approx(result.transmissibility, rel=1e-9)
        # 5e-10: the engine condenses the lathe's 10⁹ N/m joints as analyze does (no
        # eigen-solver floor; 1e-14 on linear types, tests/batch/test_condensed.py). What is
        # left, up to 7.6e-11 on these rows, is the ES types' nonlinear operating point: the
        # engine's secant iteration and analyze's Newton stop at their own tolerances (the
        # tangent stiffness of row 21 differs by 4.3e-10).
        assert row["f1_hz"] == pytest.approx(result.modes[0].frequency_hz, rel=5e-10)
    assert not np.allclose(table["f1_hz"], plain["f1_hz"], rtol=1e-3)
    solution = mountopt.solve(scaled)
    best = table[table["feasible"]].sort_values("objective").iloc[0]
    assert solution.objective == pytest.approx(best["objective"], rel=1e-9)
