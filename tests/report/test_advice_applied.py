"""Every piece of advice, applied to the problem through its edit API, does what it says.

The advice is computed on the kernel's study (:func:`mountopt.analysis.scaling.scaled_study`);
here it is applied the way a user would, by editing the problem
(``Problem.with_stiffness_scale``, :mod:`mountopt.model.edit`) and running
:func:`mountopt.analyze` again. The re-analysed check must be met, equal the value the
advice reports (the two paths build the same model: 1e-9 relative, round-off), and the
verdict must state that mount group, direction and factor.
"""

from __future__ import annotations

import re
import tomllib

import pytest

import mountopt
from mountopt.analysis.advice import advise
from mountopt.model.loading import load_problem_dict
from mountopt.report.verdict import build_verdict

from .conftest import LATHE_3DOF, ROOT

LATHE = ROOT / "problems" / "lathe.toml"

#: Limits the 3-DOF lathe as written breaks (its values: 12.76 mm, 0.005 mrad, 0.438).
BROKEN_LIMITS = {
    "max_static_deflection": {"max_static_deflection": "2 mm"},
    "max_tilt": {"max_tilt": "0.001 mrad"},
    "max_transmissibility": {"max_transmissibility": 0.3},
    "max_transmissibility_low": {"max_transmissibility": 0.41},
}


def _problem(extra: dict):
    data = tomllib.loads(LATHE_3DOF.read_text())
    data["design"].update(extra)
    return load_problem_dict(data, base_dir=LATHE_3DOF.parent)


def _check(result, constraint):
    return next(c for c in result.design_checks if c.constraint == constraint)


def _change_text(verdict) -> str:
    return "\n".join(dict(verdict.blocks)["What to change"])


def test_uniform_change_names_the_limit_it_breaks():
    """A tilt limit the lathe meets by 1 %: the softening that isolates it (× 0.449) makes
    the tilt under gravity about 1/0.449 times larger, so it must say it breaks max_tilt, as
    the re-analysis of the edited problem finds."""
    data = tomllib.loads(LATHE.read_text())
    tilt = mountopt.analyze(mountopt.load_problem(LATHE)).levelling.tilt_rad
    data.setdefault("design", {})["max_tilt"] = 1.01 * tilt
    problem = load_problem_dict(data, base_dir=LATHE.parent)
    result = mountopt.analyze(problem)
    assert _check(result, "max_tilt").ok is True
    (soften,) = [c for c in advise(result).changes if c.action == "soften"]
    names = [m.name for m in result.mounts]
    edited = mountopt.analyze(problem.with_stiffness_scale(dict.fromkeys(names, soften.factor)))
    assert _check(edited, "max_tilt").ok is False
    assert [c.constraint for c in soften.newly_broken] == ["max_tilt"]
    assert _check(edited, "max_tilt").value == pytest.approx(soften.newly_broken[0].value, rel=1e-9)
    assert "it breaks max_tilt" in _change_text(build_verdict(result))


@pytest.mark.parametrize("case", sorted(BROKEN_LIMITS))
def test_remedy_applied_through_the_problem_meets_the_check(case):
    problem = _problem(BROKEN_LIMITS[case])
    result = mountopt.analyze(problem)
    constraint = next(iter(BROKEN_LIMITS[case]))
    before = _check(result, constraint)
    assert before.ok is False  # the case is a broken check
    advice = advise(result)
    (remedy,) = [r for r in advice.remedies if r.constraint == constraint]
    edited = problem.with_stiffness_scale({m: remedy.factor for m in remedy.mounts})
    after = _check(mountopt.analyze(edited), constraint)
    assert after.ok is True
    assert after.value == pytest.approx(remedy.after.value, rel=1e-9)
    # it moved the way the advice says: towards and past the limit
    assert abs(after.value - before.limit) < abs(before.value - before.limit) or after.ok
    assert (after.value < before.value) == (not constraint.startswith("min_"))
    # every check the advice says it breaks is broken, and only those
    written_ok = {c.constraint for c in result.design_checks if c.ok}
    broken_after = {c.constraint for c in mountopt.analyze(edited).design_checks if c.ok is False}
    assert {c.constraint for c in remedy.newly_broken} == written_ok & broken_after
    # the verdict states the group, the direction and the factor
    text = _change_text(build_verdict(result))
    way = "raise" if remedy.factor > 1 else "lower"
    who = (
        "every mount"
        if len(remedy.mounts) == len(result.mounts)
        else ("mount " if len(remedy.mounts) == 1 else "mounts ") + ", ".join(remedy.mounts)
    )
    assert f"{constraint}: {way} the stiffness of {who} by" in text
    assert f"(× {remedy.factor:.4g}," in text


def test_uniform_change_for_isolation_applied_through_the_problem_isolates():
    """The lathe (6 DOF) is not isolated; each proposed uniform change, applied as a
    stiffness_scale on every mount, gives the re-analysed verdict and frequencies it
    reports (1e-9 relative: the same model built two ways)."""
    problem = mountopt.load_problem(LATHE)
    result = mountopt.analyze(problem)
    assert result.isolation.ok is False
    advice = advise(result)
    assert advice.changes
    names = [m.name for m in result.mounts]
    text = _change_text(build_verdict(result))
    for change in advice.changes:
        edited = mountopt.analyze(problem.with_stiffness_scale(dict.fromkeys(names, change.factor)))
        assert edited.isolation.ok is change.isolated is True
        frequencies = [m.frequency_hz for m in edited.modes]
        assert frequencies == pytest.approx(change.frequencies_hz, rel=1e-9)
        written_ok = {c.constraint for c in result.design_checks if c.ok} - {"isolation"}
        broken_after = {c.constraint for c in edited.design_checks if c.ok is False}
        assert {c.constraint for c in change.newly_broken} == written_ok & broken_after
        assert re.search(
            rf"{change.action.capitalize()} every mount to {change.factor:.3g} ×", text
        )


def test_a_check_no_stiffness_change_can_meet_is_said_so():
    """0.1 mm of static compression needs about 128 × the stiffness (12.76 mm now, ∝ 1/k),
    beyond the ×20 a change of type can give: the advice says so, naming the check, and
    proposes nothing for it."""
    result = mountopt.analyze(_problem({"max_static_deflection": "0.1 mm"}))
    assert _check(result, "max_static_deflection").ok is False
    advice = advise(result)
    assert not advice.remedies
    assert any(n.startswith("max_static_deflection: no stiffness change") for n in advice.notes)
    assert "max_static_deflection: no stiffness change" in _change_text(build_verdict(result))


def test_overloaded_ratings_say_the_weight_exceeds_them_and_each_remedy_what_it_worsens():
    """Four ES 2x50 under the 3-DOF lathe: 49245 N of weight against 4 × 11718 N of rating.
    The verdict says no load split can fix it (the sum is statics: vertical mounts carry the
    weight), and each single-mount remedy, applied through the problem, meets its own
    rating while it worsens exactly the other ratings it says (re-analysed)."""
    names = ["M1", "M2", "M3", "M4"]
    problem = mountopt.load_problem(LATHE_3DOF).with_types(dict.fromkeys(names, "ES 2x50"))
    result = mountopt.analyze(problem)
    weight = sum(m.static_load_n for m in result.mounts)
    capacity = sum(m.load_range_n[1] for m in result.mounts)
    assert weight == pytest.approx(result.mass_kg * 9.80665, rel=1e-9) and weight > capacity
    text = _change_text(build_verdict(result))
    assert f"carry {weight:.0f} N along their load axes in all, more than the {capacity:.0f} N" in (
        text
    )
    advice = advise(result)
    assert {r.constraint for r in advice.remedies} == {f"load_range:{n}" for n in names}
    for remedy in advice.remedies:
        edited = mountopt.analyze(
            problem.with_stiffness_scale({m: remedy.factor for m in remedy.mounts})
        )
        checks = {c.constraint: c for c in edited.design_checks}
        assert checks[remedy.constraint].ok is True
        before = {c.constraint: c for c in result.design_checks}
        worse = {
            name
            for name, c in checks.items()
            if name != remedy.constraint
            and before[name].ok is False
            and c.value > before[name].value > before[name].limit[1]  # further above
        }
        assert {c.constraint for c in remedy.worsened} == worse
        assert worse  # the weight has to go somewhere
