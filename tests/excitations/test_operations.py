"""Several operating ranges: the isolation rule for every order's forcing range, and the
floor-force figures per range; the single ``[operation]`` table keeps its meaning."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mountopt import analyze
from mountopt.analysis import build_study
from mountopt.dynamics.isolation import ForcingRange, isolation_over_ranges, isolation_verdict
from mountopt.model import InputError
from mountopt.model.loading import load_problem_dict

from .machines import natural_hz, sdof, sdof_data

FORCE = {"name": "f", "body": "b", "at": [0.0, 0.5, 0.0], "direction": [0, 1, 0], "amplitude": 50.0}
ROOT2 = np.sqrt(2.0)


def _f(**extra):
    return FORCE | extra


def test_single_operation_table_is_one_range_at_order_1():
    problem = sdof([_f()], {"speed_range": [20.0, 40.0]})
    assert [op.name for op in problem.operations] == ["operation"]
    study = build_study(problem)
    assert study.speed_range_hz == (20.0, 40.0)
    assert study.forcing_ranges == (ForcingRange("operation", 1.0, (20.0, 40.0)),)
    assert study.beyond_constant_forces == []
    iso = analyze(problem).isolation
    # f_n = 11.25 Hz < 20/√2 = 14.1 Hz: isolated, ratio 20 / 11.25
    assert iso.ok is True
    assert iso.ratio == pytest.approx(20.0 / natural_hz(), rel=1e-12)
    assert iso.window_hz == pytest.approx((20.0 / ROOT2, 40.0 * ROOT2))
    assert len(iso.ranges) == 1 and iso.breaking == ()


def test_isolation_over_ranges_breaks_where_a_mode_sits_in_a_window():
    # f_n = 11.25 Hz. idle 6–7 Hz at orders 1 and 2: order 1 forcing 6–7 Hz, window
    # [4.24, 9.90] (clear); order 2 forcing 12–14 Hz, window [8.49, 19.8] ∋ 11.25 (broken).
    # rated 25 Hz at order 1: window [17.7, 35.4] (clear).
    operations = [
        {"name": "idle", "speed_range": [6.0, 7.0], "orders": [1, 2]},
        {"name": "rated", "speed_range": [25.0, 25.0], "orders": [1]},
    ]
    problem = sdof([_f(), _f(name="2x", order=2.0)], operations)
    study = build_study(problem)
    assert study.speed_range_hz is None  # several ranges: no single speed range
    assert len(study.beyond_constant_forces) == 2  # the 2× force, the several ranges
    result = analyze(problem)
    iso = result.isolation
    assert iso.ok is False
    assert [(r.operation, r.order, r.ok) for r in iso.ranges] == [
        ("idle", 1.0, True),
        ("idle", 2.0, False),
        ("rated", 1.0, True),
    ]
    (broken,) = iso.breaking
    assert broken.forcing_hz == pytest.approx((12.0, 14.0))
    assert broken.window_hz == pytest.approx((12.0 / ROOT2, 14.0 * ROOT2))
    assert broken.offending_hz == pytest.approx((natural_hz(),))
    assert iso.window_hz == broken.window_hz
    assert any("'idle' at order 2" in w for w in result.warnings)
    doc = json.loads(result.to_json())
    assert doc["isolation"]["breaking"][0]["operation"] == "idle"
    assert doc["isolation"]["breaking"][0]["order"] == 2.0
    # Ratios per range: forcing_lo / highest natural frequency below it (none below 6 Hz).
    assert iso.ranges[0].ratio is None
    assert iso.ranges[1].ratio == pytest.approx(12.0 / natural_hz())
    assert iso.ratio == pytest.approx(12.0 / natural_hz())


def test_window_edges_are_inclusive_on_random_instances():
    # The union rule equals the per-range rule of isolation_verdict, and a mode exactly on
    # a window edge breaks it (closed interval), on thousands of random instances.
    rng = np.random.default_rng(3)
    for _ in range(3000):
        freqs = np.sort(rng.uniform(0.5, 80.0, size=rng.integers(1, 7)))
        ranges = tuple(
            ForcingRange(
                f"r{i}",
                float(rng.choice([0.5, 1.0, 2.0, 3.0])),
                tuple(sorted(rng.uniform(2, 60, 2))),
            )
            for i in range(rng.integers(1, 4))
        )
        required = float(rng.uniform(1.1, 3.0))
        if rng.random() < 0.3:  # put a mode exactly on an edge
            r = ranges[0]
            freqs[0] = r.frequency_range_hz[0] / required
        verdicts = isolation_over_ranges(freqs, ranges, required)
        for r, v in zip(ranges, verdicts, strict=True):
            lo, hi = r.frequency_range_hz
            inside = [(f >= lo / required) and (f <= hi * required) for f in freqs]
            assert v.ok == (not any(inside))
            assert v == isolation_verdict(freqs, (lo, hi), required)


def test_orders_default_to_those_of_the_excitations():
    problem = sdof([_f(), _f(name="3x", order=3.0)], [{"name": "run", "speed_range": [20, 30]}])
    study = build_study(problem)
    assert [(r.operation, r.order) for r in study.forcing_ranges] == [("run", 1.0), ("run", 3.0)]


def test_figures_per_range_against_the_single_coordinate_closed_form():
    # Floor force of a constant 50 N force on the SDOF: |k + icω| |y|, y = F / (k − mω² + icω);
    # largest over 101 speeds of each range, at the force's own order.
    from .machines import C_VERTICAL, K_VERTICAL, MASS

    operations = [
        {"name": "low", "speed_range": [5.0, 8.0], "orders": [1]},
        {"name": "high", "speed_range": [20.0, 30.0], "orders": [1, 3]},
    ]
    problem = sdof([_f(), _f(name="3x", order=3.0)], operations)
    result = analyze(problem)
    expected = {}
    for name, (lo, hi), orders in (("low", (5.0, 8.0), [1]), ("high", (20.0, 30.0), [1, 3])):
        for order in orders:
            omega = 2 * np.pi * order * np.linspace(lo, hi, 101)
            z = K_VERTICAL - MASS * omega**2 + 1j * C_VERTICAL * omega
            floor = np.abs((K_VERTICAL + 1j * C_VERTICAL * omega) * 50.0 / z)
            expected[(name, order)] = (floor.max(), floor.max() / 50.0)
    got = {(f.operation, f.order): (f.floor_force_n, f.transmissibility) for f in result.operations}
    assert set(got) == set(expected)
    for key, (floor, ratio) in expected.items():
        assert got[key][0] == pytest.approx(floor, rel=1e-10)
        assert got[key][1] == pytest.approx(ratio, rel=1e-10)
    assert result.floor_force_n == pytest.approx(max(v[0] for v in expected.values()), rel=1e-10)
    assert result.transmissibility == pytest.approx(max(v[1] for v in expected.values()), rel=1e-10)


def test_order_3_response_is_the_constant_force_response_at_three_times_the_speed():
    problem = sdof(
        [_f(), _f(name="3x", order=3.0)], {"speed_range": [4.0, 12.0]}, speeds=[4.0, 12.0]
    )
    first, third = analyze(problem).responses
    assert first.speed_hz is None and third.speed_hz is not None
    speed = np.asarray(third.speed_hz)
    np.testing.assert_allclose(speed, np.linspace(4.0, 12.0, 301))
    np.testing.assert_allclose(third.frequency_hz, 3 * speed)
    from .machines import C_VERTICAL, K_VERTICAL, MASS

    omega = 2 * np.pi * 3 * speed
    y = 50.0 / np.abs(K_VERTICAL - MASS * omega**2 + 1j * C_VERTICAL * omega)
    np.testing.assert_allclose(third.mounts[0].displacement_m["y"], y, rtol=1e-10)


def test_amplitude_table_is_pchip_over_speed_and_scales_the_response():
    from scipy.interpolate import PchipInterpolator

    table = {"speed_hz": ["300 rpm", 10.0, 20.0, 30.0], "amplitude": [10.0, 40.0, 45.0, 120.0]}
    spec = {k: v for k, v in FORCE.items() if k != "amplitude"} | {"amplitude_table": table}
    problem = sdof([spec], {"speed_range": [5.0, 30.0]})
    response = analyze(problem).responses[0]
    speed = np.asarray(response.speed_hz)
    a = PchipInterpolator([5.0, 10.0, 20.0, 30.0], [10.0, 40.0, 45.0, 120.0])(speed)
    np.testing.assert_allclose(response.amplitude, a, rtol=1e-12)
    unit = analyze(sdof([_table_unit()], {"speed_range": [5.0, 30.0]})).responses[0]
    np.testing.assert_allclose(
        response.mounts[0].displacement_m["y"],
        np.asarray(unit.mounts[0].displacement_m["y"]) * a,
        rtol=1e-12,
    )
    # ratios are per unit amplitude: the same for both
    np.testing.assert_allclose(response.total_force_ratio, unit.total_force_ratio, rtol=1e-12)


def _table_unit():
    spec = {k: v for k, v in FORCE.items() if k != "amplitude"}
    return spec | {"amplitude_table": {"speed_hz": [5.0, 30.0], "amplitude": [1.0, 1.0]}}


@pytest.mark.parametrize(
    ("operation", "field"),
    [
        ([{"speed_range": [1, 2]}], "operation[0].name"),
        (
            [{"name": "a", "speed_range": [1, 2]}, {"name": "a", "speed_range": [3, 4]}],
            "operation[1].name",
        ),
        ([{"name": "a", "speed_range": [2, 1]}], "operation[0].speed_range"),
        ({"speed_range": [2, 1]}, "operation.speed_range"),
        ({"speed_range": [0, 1]}, "operation.speed_range[0]"),
        ([{"name": "a", "speed_range": [1, 2], "orders": [1, 1.0]}], "operation[0].orders[1]"),
        ([{"name": "a", "speed_range": [1, 2], "orders": []}], "operation[0].orders"),
        ([{"name": "a", "speed_range": [1, 2], "speed": 3}], "operation[0].speed"),
        ([], "operation"),
        ([3], "operation[0]"),
        ([{"name": "a", "speed_range": [1, 2], "orders": [3]}], "excitations[0].order"),
    ],
)
def test_bad_operations_name_the_field(operation, field):
    with pytest.raises(InputError) as info:
        sdof([_f()], operation)
    assert info.value.field == field, str(info.value)


def test_amplitude_table_must_cover_the_operations():
    spec = _table_unit()
    with pytest.raises(InputError) as info:
        sdof([spec], {"speed_range": [4.0, 30.0]})
    assert info.value.field == "excitations[0].amplitude_table.speed_hz"
    assert "4–30 Hz" in info.value.message


def test_solve_reads_orders_and_ranges_as_analyze_does():
    # solve's objective over another order and several ranges is analyze's figure of the
    # design (a fixed design: the search has one candidate)
    import mountopt
    from mountopt.optimize import solve

    cases = [
        ([_f(name="3x", order=3.0)], {"speed_range": [20.0, 30.0]}),
        ([_f()], [{"name": "a", "speed_range": [20, 30]}, {"name": "b", "speed_range": [40, 50]}]),
    ]
    for excitations, operation in cases:
        problem = sdof(excitations, operation)
        result = solve(problem)
        assert result.status == "optimal"
        assert result.objective == pytest.approx(
            mountopt.analyze(problem).transmissibility, rel=1e-8
        )


def test_solve_moves_free_positions_under_an_order_3_excitation():
    # the position step is the joint program over every running case (it used to refuse
    # anything beyond constant forces at order 1): what solve returns is analyze's figure
    from mountopt.optimize import solve

    data = sdof_data([_f(name="3x", order=3.0)], {"speed_range": [20.0, 30.0]})
    data["mounts"][0]["region"] = {"min": [-0.1, 0.5, -0.1], "max": [0.1, 0.5, 0.1]}
    problem = load_problem_dict(data)
    result = solve(problem)
    assert result.status in ("optimal", "feasible")
    placed = data.copy()
    placed["mounts"] = [dict(data["mounts"][0], at=list(result.mounts[0].at))]
    del placed["mounts"][0]["region"]
    again = analyze(load_problem_dict(placed))
    assert result.objective == pytest.approx(again.transmissibility, rel=1e-9)
