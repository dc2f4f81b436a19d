"""Every move of the mounts the advice proposes, applied through the problem, does what it says.

The advice moves the mounts in the kernel's study (:func:`mountopt.analysis.moves.moved_study`);
here each move is applied the way a user would, ``Problem.with_positions`` with the remedy's
points, and :func:`mountopt.analyze` runs again from the edited problem. The re-analysed check
must be met and equal the value the advice reports: the two paths build the same model from the
same points, so they agree to round-off (1e-9 relative; a tilt near zero is the difference of
nearly equal compressions, so it gets an absolute 1e-12 rad beside it, 1e-8 of the written
tilt). The checks the move breaks must be exactly those the re-analysis finds broken.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import mountopt
from mountopt.analysis.advice import MAX_FACTOR, advise
from mountopt.model.edit import problem_from_dict
from mountopt.model.loading import load_problem_dict
from mountopt.report.verdict import build_verdict
from tests.optimize.small_problems import TYPES, catalog, symmetric_data

ROOT = Path(__file__).resolve().parents[2]
LATHE = ROOT / "problems" / "lathe.toml"

#: The box's own type with a narrow load rating: the off-centre box breaks it at two mounts.
NARROW = {"narrow": ([2.0e5, 4.0e5, 2.4e5], [250.0, 700.0, 250.0], [1300.0, 1650.0], 12.0)}


def _lathe(extra: dict):
    data = tomllib.loads(LATHE.read_text())
    data.setdefault("design", {}).update(extra)
    return load_problem_dict(data, base_dir=LATHE.parent)


def _box(speed, *, cog=(0.0, 0.1, 0.0), half=(0.12, 0.08), kind="medium", types=None, regions=()):
    """The 600 kg test box with its four mounts at (±half[0], 0, ±half[1]) of one type."""
    data = symmetric_data()
    data["bodies"][0]["cog"] = list(cog)
    for mount in data["mounts"]:
        sx, _, sz = np.sign(mount["at"])
        mount["at"] = [float(sx * half[0]), 0.0, float(sz * half[1])]
        mount["type"] = kind
    for name, region in regions:
        data["mounts"][int(name[1:]) - 1]["region"] = region
    data["operation"]["speed_range"] = list(speed)
    data["catalogs"] = [catalog({**TYPES, **(types or {})})]
    return problem_from_dict(data)


def _check(result, constraint):
    return next(c for c in result.design_checks if c.constraint == constraint)


def _applied(problem, result, move):
    """Apply a move through the problem, re-analyse, and require what the advice says."""
    edited = problem.with_positions(dict(move.positions))
    again = mountopt.analyze(edited)
    after = _check(again, move.constraint)
    assert after.ok is True
    if move.after.value is None:
        assert after.value is None
    else:
        assert after.value == pytest.approx(move.after.value, rel=1e-9, abs=1e-12)
    written_ok = {c.constraint for c in result.design_checks if c.ok}
    broken_after = {c.constraint for c in again.design_checks if c.ok is False}
    assert {c.constraint for c in move.newly_broken} == written_ok & broken_after
    # vertical coordinates never change, and a mount with a region stays inside it
    for mount, (name, at) in zip(problem.mounts, move.positions, strict=True):
        assert name == mount.name and at[1] == mount.at[1]
        if mount.region is not None:
            assert all(
                lo - 1e-12 <= v <= hi + 1e-12
                for lo, v, hi in zip(mount.region.min, at, mount.region.max, strict=True)
            )
    return again


def test_centring_the_lathe_levels_it():
    """The lathe tilts 2.36 mrad under its off-centre head; a 0.1 mrad limit is broken. The
    move puts the secant-stiffness centre under the centre of gravity (x −0.200 m, the head's
    side), and the re-analysed lathe tilts less than 1e-6 rad with equal mount loads."""
    problem = _lathe({"max_tilt": "0.1 mrad"})
    result = mountopt.analyze(problem)
    assert _check(result, "max_tilt").ok is False
    (move,) = [m for m in advise(result).moves if m.constraint == "max_tilt"]
    assert move.action == "centre" and move.held == ()
    assert move.shift_m[1] == 0.0 and move.shift_m[0] < -0.1  # towards the heavy end
    again = _applied(problem, result, move)
    assert again.levelling.tilt_rad < 1e-6
    loads = [m.static_load_n for m in again.mounts]
    # one type, level: equal loads, up to the 0.1 N (1e-5) the bodies' deformation on their
    # joints leaves (a rigid box below gets them equal to 1e-9)
    assert max(loads) - min(loads) < 1e-4 * max(loads)
    text = "\n".join(dict(build_verdict(result).blocks)["What to change"])
    assert "max_tilt: move every mount by (-0.1997" in text


def test_centring_meets_the_ratings_an_off_centre_cog_breaks():
    """Centre of gravity 0.04 m off in x: the near mounts carry more than the 1650 N rating,
    the far ones less than 1300 N. Centred, all four carry 1471 N (the weight over four)."""
    problem = _box((20.0, 40.0), cog=(0.04, 0.3, 0.01), kind="narrow", types=NARROW)
    result = mountopt.analyze(problem)
    broken = {c.constraint for c in result.design_checks if c.ok is False}
    assert {c for c in broken if c.startswith("load_range")}, broken
    moves = [m for m in advise(result).moves if m.constraint.startswith("load_range")]
    assert {m.constraint for m in moves} == {c for c in broken if c.startswith("load_range")}
    for move in moves:
        again = _applied(problem, result, move)
        assert [m.static_load_n for m in again.mounts] == pytest.approx(
            [600.0 * 9.80665 / 4] * 4, rel=1e-9
        )


def test_a_region_holds_a_mount_and_the_advice_says_so():
    """M1 may move only 5 mm in x: the centring shift (+0.04 m) is clipped there; the others
    move on until the secant centre is under the centre of gravity. The remedy names M1."""
    m1 = _box((20.0, 40.0)).mounts[0].at
    region = {"min": [m1[0] - 0.1, -0.1, m1[2] - 0.1], "max": [m1[0] + 0.005, 0.1, m1[2] + 0.1]}
    problem = _box(
        (20.0, 40.0), cog=(0.04, 0.3, 0.01), kind="narrow", types=NARROW, regions=[("M1", region)]
    )
    result = mountopt.analyze(problem)
    advice = advise(result)
    moves = [m for m in advice.moves if m.action == "centre"]
    assert moves, advice.notes
    for move in moves:
        assert move.held == ("M1",)
        assert dict(move.positions)["M1"][0] == pytest.approx(m1[0] + 0.005, abs=1e-12)
        _applied(problem, result, move)
    text = "\n".join(dict(build_verdict(result).blocks)["What to change"])
    assert "(M1 held at the edge of its region)" in text


@pytest.mark.parametrize(
    ("speed", "actions"),
    [((1.0, 1.8), {"spread"}), ((1.5, 2.5), {"spread", "draw in"})],
)
def test_spreading_or_drawing_in_moves_the_rocking_modes_out_of_the_window(speed, actions):
    """Mounts at ±0.12 × ±0.08 m, inside the box's radius of gyration: the three rotation
    modes (1.9–2.1 Hz) lie below the translations (5.8–8.2 Hz) and inside the window.
    Spreading lifts them above it; where the window's low edge allows, drawing in drops them
    below it. The translations hardly move, so each verified move isolates."""
    problem = _box(speed)
    result = mountopt.analyze(problem)
    assert result.isolation.ok is False
    moves = [m for m in advise(result).moves if m.constraint == "isolation"]
    assert {m.action for m in moves} == actions
    text = "\n".join(dict(build_verdict(result).blocks)["What to change"])
    for move in moves:
        assert (move.spread > 1) == (move.action == "spread")
        again = _applied(problem, result, move)
        assert again.isolation.ok is True
        assert f"isolation: {move.action} the mounts: their horizontal distances" in text
        assert f"× {move.spread:.4g}" in text


def test_a_mode_spacing_cannot_move_out_is_named():
    """The lathe's modes in the window (7.15–9.00 Hz) rock on the mounts' horizontal
    stiffness too, through the 0.667 m height of its centre of gravity: drawn in ÷ 3 the roll
    still stands at 8.47 Hz (rx), inside [7.07, 70.7] Hz; spreading only raises the modes.
    The advice proposes no move for isolation and names the mode that stays."""
    result = mountopt.analyze(mountopt.load_problem(LATHE))
    advice = advise(result)
    assert not [m for m in advice.moves if m.constraint == "isolation"]
    (note,) = [n for n in advice.notes if n.startswith("isolation: no spacing of the mounts")]
    assert note.endswith("(drawn in ÷ 3, 8.47 Hz (rx) stay in the window)")


def test_every_move_on_random_boxes_is_verified_through_the_problem():
    """30 seeded boxes (centre of gravity off by up to 0.05 m, mount spacing and speeds
    random): every move the advice proposes, applied through the problem, meets its check
    with the reported value, and breaks exactly what it says."""
    rng = np.random.default_rng(7)
    proposed = 0
    for _ in range(30):
        cog = (rng.uniform(-0.05, 0.05), rng.uniform(0.05, 0.6), rng.uniform(-0.03, 0.03))
        half = (rng.uniform(0.08, 0.6), rng.uniform(0.06, 0.4))
        low = rng.uniform(0.8, 20.0)
        problem = _box((low, low * rng.uniform(1.2, 2.5)), cog=cog, half=half)
        data = problem.to_dict()
        data["design"]["max_tilt"] = 1e-4
        problem = problem_from_dict(data)
        result = mountopt.analyze(problem)
        advice = advise(result)
        for move in advice.moves:
            _applied(problem, result, move)
            proposed += 1
        # a stiffness remedy stays within a change of type (seed 7, box 11 once stepped to
        # a factor whose forces overflowed, before the bound was checked ahead of the step)
        assert all(1 / MAX_FACTOR <= r.factor <= MAX_FACTOR for r in advice.remedies)
    assert proposed >= 15  # the instances do exercise the moves


def test_a_centred_machine_gets_no_centring_and_is_told_why():
    """Centre of gravity over the mounts' centre: every hard mount carries 1471 N, under its
    1500 N minimum. Moving them together cannot change that; the note says the elastic
    centre already stands under the centre of gravity, and no move is proposed for it."""
    result = mountopt.analyze(_box((20.0, 40.0), kind="hard"))
    broken = [c.constraint for c in result.design_checks if c.ok is False]
    assert {f"load_range:M{i}" for i in range(1, 5)} <= set(broken)
    advice = advise(result)
    assert not [m for m in advice.moves if m.action == "centre"]
    for i in range(1, 5):
        assert (
            f"load_range:M{i}: the elastic centre of the mounts already stands under the centre "
            "of gravity" in "\n".join(advice.notes)
        )


def test_one_move_meeting_several_checks_is_one_sentence():
    """The off-centre box breaks two ratings and a tilt limit; the one centring move meets
    all three. The verdict says it once, naming the three checks and each value after."""
    problem = _box((20.0, 40.0), cog=(0.04, 0.3, 0.01), kind="narrow", types=NARROW)
    data = problem.to_dict()
    data["design"]["max_tilt"] = 1e-4
    problem = problem_from_dict(data)
    result = mountopt.analyze(problem)
    moves = [m for m in advise(result).moves if m.action == "centre"]
    assert len(moves) >= 3 and len({m.positions for m in moves}) == 1
    text = "\n".join(dict(build_verdict(result).blocks)["What to change"])
    (sentence,) = [line for line in text.splitlines() if "move every mount by" in line]
    assert sentence.startswith(", ".join(m.constraint for m in moves) + ": move every mount by")
    for move in moves:
        assert f"{move.constraint} is then " in sentence
