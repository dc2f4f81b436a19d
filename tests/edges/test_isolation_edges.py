"""The isolation rule at its edges (DESIGN §5), in the kernel, in `analyze` and in the batched
engine that `sweep` and `solve` use, which must agree with `analyze` on every edge.

The window is the closed interval [speed_range[0]/required, speed_range[1]·required]. The
cases put a mode exactly on each end. Exactness: the ratio 2 and the speeds f·2, f/2, f/4
are powers-of-two scalings of a computed frequency f, so speed/2 and speed·2 give f back
bit for bit, and "on the edge" means equal, not merely close.
"""

from __future__ import annotations

import numpy as np
import pytest

import mountopt
from mountopt.dynamics import isolation_verdict, mount_damping_ratio

from .machines import machine, typed_machine

DESIGN = ("soft", "hard", "hard", "soft")  # one type per mount: a sweep of a single design


# -- the kernel rule ------------------------------------------------------------------------


def test_mode_on_lower_window_edge_offends():
    verdict = isolation_verdict(np.array([2.0, 5.0]), (10.0, 20.0), 2.0)
    assert verdict.window_hz == (5.0, 40.0)
    assert verdict.offending == (1,)
    assert not verdict.ok


def test_mode_on_upper_window_edge_offends():
    verdict = isolation_verdict(np.array([2.0, 40.0]), (10.0, 20.0), 2.0)
    assert verdict.offending == (1,)
    assert not verdict.ok


def test_modes_just_outside_the_window_pass():
    below, above = np.nextafter(5.0, 0.0), np.nextafter(40.0, np.inf)
    verdict = isolation_verdict(np.array([below, above]), (10.0, 20.0), 2.0)
    assert verdict.ok and verdict.offending == ()


def test_mode_between_the_running_speeds_offends():
    verdict = isolation_verdict(np.array([1.0, 15.0, 50.0]), (10.0, 20.0), 2.0)
    assert verdict.offending == (1,)


def test_ratio_uses_the_highest_mode_below_the_lowest_speed_only():
    # modes on both sides of the speeds: 20 Hz sits at speed_range[1] and must not count
    verdict = isolation_verdict(np.array([5.0, 20.0]), (10.0, 20.0), 1.5)
    assert verdict.ratio == 2.0  # 10 / 5, not 10 / 20
    assert verdict.offending == (1,)  # window [6.67, 30] Hz


def test_ratio_takes_the_highest_of_several_modes_below():
    assert isolation_verdict(np.array([2.0, 4.0, 3.0]), (10.0, 20.0)).ratio == 2.5  # 10 / 4


def test_mode_at_the_lowest_speed_is_not_below_it():
    # strict "below": a mode at 10 Hz is in the window, the ratio comes from the 5 Hz mode
    verdict = isolation_verdict(np.array([5.0, 10.0]), (10.0, 20.0), 2.0)
    assert verdict.ratio == 2.0


def test_a_mode_below_1_hz_counts():
    # any positive frequency is a suspension mode: 0.5 Hz below 10 Hz gives the ratio 20
    assert isolation_verdict(np.array([0.5]), (10.0, 20.0)).ratio == 20.0


def test_free_motions_do_not_give_a_ratio():
    # a zero frequency (free motion) is not a suspension mode below the speeds
    assert isolation_verdict(np.array([0.0]), (10.0, 20.0)).ratio is None
    assert isolation_verdict(np.array([0.0, 4.0]), (10.0, 20.0)).ratio == 2.5


def test_no_mode_below_gives_no_ratio_and_stiff_modes_above_pass():
    # window [5, 40] Hz: 30 Hz offends, 50 Hz is a stiff mode above it
    verdict = isolation_verdict(np.array([30.0, 50.0]), (10.0, 20.0), 2.0)
    assert verdict.ratio is None
    assert verdict.offending == (0,)


def test_required_ratio_is_reported_and_default_is_sqrt2():
    verdict = isolation_verdict(np.array([1.0]), (10.0, 20.0))
    assert verdict.required == np.sqrt(2.0)
    assert verdict.window_hz == (10.0 / np.sqrt(2.0), 20.0 * np.sqrt(2.0))


# -- analyze ----------------------------------------------------------------------------------


def _analyze_frequencies(problem_factory) -> list[float]:
    return [m.frequency_hz for m in mountopt.analyze(problem_factory(speed_range=None)).modes]


@pytest.mark.parametrize("factory", [machine, lambda **kw: typed_machine(DESIGN, **kw)])
def test_analyze_counts_a_mode_on_the_lower_edge(factory):
    top = _analyze_frequencies(factory)[-1]
    result = mountopt.analyze(factory(speed_range=(2.0 * top, 3.0 * top)))
    assert result.isolation.window_hz[0] == top  # exact: (2 f) / 2
    assert result.isolation.ok is False
    assert result.isolation.offending_hz == (top,)


@pytest.mark.parametrize("factory", [machine, lambda **kw: typed_machine(DESIGN, **kw)])
def test_analyze_counts_a_mode_on_the_upper_edge(factory):
    bottom = _analyze_frequencies(factory)[0]
    result = mountopt.analyze(factory(speed_range=(bottom / 4.0, bottom / 2.0)))
    assert result.isolation.window_hz[1] == bottom
    assert result.isolation.ok is False
    assert result.isolation.offending_hz == (bottom,)
    assert result.isolation.ratio is None  # nothing lies below speed_range[0]


def test_analyze_ratio_with_modes_on_both_sides():
    freqs = _analyze_frequencies(machine)
    low, high = 0.5 * (freqs[2] + freqs[3]), freqs[4]  # modes 1–3 below, mode 5 at high
    result = mountopt.analyze(machine(speed_range=(low, high), isolation_ratio=1.01))
    assert result.isolation.ratio == pytest.approx(low / freqs[2], rel=1e-12)
    assert freqs[4] in result.isolation.offending_hz


# -- the batched engine (sweep) against analyze ----------------------------------------------
# The engine computes its frequencies with its own eigen-solver (whitened stiffness, eigvalsh),
# which agrees with analyze's to ~1e-15 relative but not bit for bit: a mode exactly on an
# edge of one is a few ulp off the edge of the other. So each is put exactly on its own edge,
# and the two are compared where the modes clear the edges by a relative 1e-9.


def _sweep_row(**kwargs):
    table = mountopt.sweep(typed_machine(DESIGN, **kwargs))
    assert len(table) == 1
    return table.iloc[0]


def _sweep_frequencies() -> list[float]:
    row = _sweep_row(speed_range=(1000.0, 2000.0))
    return [float(row[f"f{i}_hz"]) for i in range(1, 7)]


def test_sweep_counts_a_mode_on_the_lower_edge_like_analyze():
    top = _sweep_frequencies()[-1]
    speed = (2.0 * top, 3.0 * top)
    row = _sweep_row(speed_range=speed)
    assert not row["isolation_ok"]
    assert not row["feasible"]


def test_sweep_counts_a_mode_on_the_upper_edge_like_analyze():
    bottom = _sweep_frequencies()[0]
    speed = (bottom / 4.0, bottom / 2.0)
    row = _sweep_row(speed_range=speed)
    assert not row["isolation_ok"]
    assert np.isnan(row["isolation_ratio"])  # no mode below speed_range[0]


@pytest.mark.parametrize("side", ["above the window", "below the window"])
def test_sweep_passes_modes_just_outside_the_window_like_analyze(side):
    freqs = _sweep_frequencies()
    # every mode outside the window by a relative 1e-9, far more than the ~1e-14 by which
    # the engine's and analyze's eigenvalues differ
    if side == "above the window":  # window ends just below the lowest mode
        speed = (freqs[0] / 4.0, freqs[0] / 2.0 * (1.0 - 1e-9))
    else:  # window starts just above the highest mode
        speed = (2.0 * freqs[-1] * (1.0 + 1e-9), 3.0 * freqs[-1])
    row = _sweep_row(speed_range=speed)
    result = mountopt.analyze(typed_machine(DESIGN, speed_range=speed))
    assert row["isolation_ok"] and result.isolation.ok is True
    if result.isolation.ratio is None:
        assert np.isnan(row["isolation_ratio"])
    else:
        assert row["isolation_ratio"] == pytest.approx(result.isolation.ratio, rel=1e-12)


def test_sweep_ratio_with_modes_on_both_sides_equals_analyze():
    freqs = _sweep_frequencies()
    speed = (0.5 * (freqs[2] + freqs[3]), freqs[4])
    row = _sweep_row(speed_range=speed, isolation_ratio=1.01)
    result = mountopt.analyze(typed_machine(DESIGN, speed_range=speed, isolation_ratio=1.01))
    # both are speed_range[0] / f3; the two eigen-solvers agree to ~1e-14 relative
    assert row["isolation_ratio"] == pytest.approx(speed[0] / freqs[2], rel=1e-12)
    assert row["isolation_ratio"] == pytest.approx(result.isolation.ratio, rel=1e-12)
    assert not row["isolation_ok"] and result.isolation.ok is False


# -- the damping ratio of one mount (eq. 34) --------------------------------------------------


def test_mount_damping_ratio_closed_form():
    # ζ = b / (2√(c m)): b = 400 N s/m, c = 4e6 N/m, m = 100 kg → 400 / (2·2e4) = 0.01
    assert mount_damping_ratio(400.0, 4.0e6, 100.0) == pytest.approx(0.01, rel=1e-15)
    # below 1 kg and 1 N/m the formula still holds (no threshold but zero)
    assert mount_damping_ratio(1.0, 0.5, 2.0) == pytest.approx(0.5, rel=1e-15)
    assert mount_damping_ratio(1.0, 2.0, 0.5) == pytest.approx(0.5, rel=1e-15)


@pytest.mark.parametrize(("stiffness", "mass"), [(4.0e5, 0.0), (0.0, 100.0), (4.0e5, -5.0)])
def test_mount_without_mass_or_stiffness_has_no_damping_ratio(stiffness, mass):
    assert np.isnan(mount_damping_ratio(400.0, stiffness, mass))


def test_analyze_reports_each_mounts_damping_ratio_from_its_static_load():
    from .machines import MOUNTS

    result = mountopt.analyze(machine())
    for (_, _, _, k), mount in zip(MOUNTS, result.mounts, strict=True):
        share = mount.static_load_n / 9.80665  # m = static load / g (eq. 34)
        damping = 0.002 * k[1]  # machine_dict's damping along the load axis
        expected = damping / (2.0 * np.sqrt(k[1] * share))
        assert mount.damping_ratio == pytest.approx(expected, rel=1e-12)


def test_required_ratio_is_a_float():
    verdict = isolation_verdict(np.array([1.0]), (10.0, 20.0), 2)
    assert type(verdict.required) is float and verdict.required == 2.0
