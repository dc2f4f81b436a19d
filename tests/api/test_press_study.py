"""``examples/press_study.py``, a design study from scratch, runs and what it writes holds.

Run as a user runs it (``python examples/press_study.py --out DIR``, in-process by
``runpy``); its summary is checked by a second route: the move it applies meets the tilt limit
when applied again through the problem (the value to 1e-9: the same model built twice), the
front equals a brute-force domination check of the library's sweep, the pick is the tolerance
study's most robust row, and the chosen design's figures equal the sweep's row (1e-9: the
per-design kernel against the batched engine).
"""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path

import pytest

import mountopt

from ..sweep.test_pareto import brute_force
from .conftest import ROOT

EXAMPLE = ROOT / "examples" / "press_study.py"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("press-study")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sys, "argv", [str(EXAMPLE), "--out", str(out)])
        namespace = runpy.run_path(str(EXAMPLE), run_name="__main__")
    return json.loads((out / "summary.json").read_text()), namespace


def test_the_drawn_press_tilts_and_the_centring_move_levels_it(study):
    summary, namespace = study
    problem = namespace["press"]()
    assert summary["drawn"]["broken"] == ["max_tilt"]  # 2.7 mrad against 2 mrad
    (move,) = summary["moves"]
    assert move["action"] == "centre" and move["constraint"] == "max_tilt"
    moved = mountopt.analyze(problem.with_positions(move["positions"]))
    assert moved.levelling.tilt_rad == pytest.approx(move["after"], rel=1e-9, abs=1e-12)
    assert summary["moved"]["checks"]["max_tilt"]["ok"] is True


def test_the_front_and_the_pick_follow_from_the_sweep(study):
    summary, namespace = study
    problem = namespace["press"]()
    (move,) = summary["moves"]
    table = mountopt.sweep(problem.with_positions(move["positions"]))
    feasible = table[table["feasible"]]
    assert (summary["designs"], summary["feasible"]) == (5**4, len(feasible))
    values = feasible[["transmissibility", "deflection_max_m"]].to_numpy(float)
    assert sorted(summary["front"]) == sorted(feasible["design"][brute_force(values)])
    rows = summary["study"]
    front = table[table["design"].isin(summary["front"])]
    assert [r["design"] for r in rows] == front.sort_values("transmissibility").head(3)[
        "design"
    ].tolist()
    ranked = sorted(rows, key=lambda r: (-r["feasible_share"], r["worst_objective"]))
    chosen = summary["chosen"]
    assert chosen["design"] == ranked[0]["design"]
    row = table.set_index("design").loc[chosen["design"]]
    assert chosen["types"] == {m: row[m] for m in ("M1", "M2", "M3", "M4")}
    assert chosen["transmissibility"] == pytest.approx(row["transmissibility"], rel=1e-9)
    assert all(c["ok"] for c in chosen["checks"].values())
    assert Path(summary["figure"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
