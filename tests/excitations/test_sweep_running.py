"""``sweep`` with every excitation kind over two ranges, and its refusal of free tilts."""

from __future__ import annotations

import numpy as np
import pytest

import mountopt
from mountopt.model.loading import load_problem_dict

from ..batch.cases import catalog, reference
from .test_engine_running import running_box

# the sweep's rows are the batched engine's figures, analyze's to round-off (see
# test_engine_running): 1e-8 relative
RTOL = 1e-8


@pytest.mark.parametrize("objective", ["floor_force", "transmissibility"])
def test_sweep_rows_are_analyze_figures(objective):
    data = running_box("tables", point=False).model_dump()
    data["design"]["objective"] = objective
    problem = load_problem_dict(data, catalog=catalog("tables"))
    table = mountopt.sweep(problem, limit=20)
    assert len(table) == 20
    if objective == "floor_force":
        assert np.array_equal(table["objective"], table["floor_force_n"])
    else:
        assert "floor_force_n" not in table.columns
    names = [m.name for m in problem.mounts]
    index = {t: i for i, t in enumerate(problem.mounts[0].types)}
    for _, row in table.iloc[::4].iterrows():
        groups = np.array([index[row[n]] for n in names])
        checked = reference(problem, groups)
        expected = checked.floor_force_n if objective == "floor_force" else checked.transmissibility
        assert row["objective"] == pytest.approx(expected, rel=RTOL)
        assert row["transmissibility"] == pytest.approx(checked.transmissibility, rel=RTOL)
        assert bool(row["isolation_ok"]) == checked.isolation.ok


def test_sweep_refuses_free_tilts_with_the_reason():
    data = running_box("linear").model_dump()
    data["mounts"][0]["tilt"] = {"axis": [1.0, 0.0, 0.0], "min": 0.0, "max": 0.5}
    problem = load_problem_dict(data, catalog=catalog("linear"))
    with pytest.raises(NotImplementedError, match="free tilt on mount 'M1': sweep evaluates"):
        mountopt.sweep(problem, limit=4)
