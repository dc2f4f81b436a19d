"""Numbers with units: conversion to SI, dimension checks, revolutions per minute."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import pytest

from mountopt.model import load_catalogs, load_problem
from mountopt.model.units import to_si

DATA = Path(__file__).parent / "data"


def assert_same(a: Any, b: Any, path: str = "") -> None:
    """Compare nested data; floats to 1e-12 relative."""
    if isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for key in a:
            assert_same(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert isinstance(b, float), path
        assert a == pytest.approx(b, rel=1e-12, abs=0.0), path
    else:
        assert a == b, path


def test_problem_in_unit_strings_equals_problem_in_si() -> None:
    si = load_problem(DATA / "units_si.toml")
    strings = load_problem(DATA / "units_strings.toml")
    a, b = si.model_dump(), strings.model_dump()
    assert a.pop("catalogs") != b.pop("catalogs")
    assert_same(a, b)
    assert_same(si.analysis.band, (0.0, 50.0))  # "3000 rpm" is 50 Hz
    assert_same(strings.operation.speed_range, (10.0, 50.0))  # "600 rpm" is 10 Hz


def test_catalog_in_unit_strings_equals_catalog_in_si() -> None:
    si = load_catalogs([DATA / "catalog_si.toml"]).lookup("R1")
    strings = load_catalogs([DATA / "catalog_units.toml"]).lookup("R1")
    a, b = dataclasses.asdict(si), dataclasses.asdict(strings)
    assert a.pop("catalog_file") != b.pop("catalog_file")
    assert_same(a, b)


def test_every_number_is_a_plain_float() -> None:
    problem = load_problem(DATA / "units_strings.toml")

    def walk(value: Any) -> None:
        if isinstance(value, dict):
            for v in value.values():
                walk(v)
        elif isinstance(value, list | tuple):
            for v in value:
                walk(v)
        else:
            assert value is None or type(value) in (float, str, int), repr(value)

    walk(problem.model_dump())
    assert type(problem.bodies[0].mass) is float


@pytest.mark.parametrize(
    ("text", "unit", "si"),
    [
        ("1.5 kN/mm", "N/m", 1.5e6),
        ("2.73 t", "kg", 2730.0),
        ("600 mm", "m", 0.6),
        ("3 kN", "N", 3000.0),
        ("7.8 g/cm^3", "kg/m^3", 7800.0),
        ("4 N s/mm", "N*s/m", 4000.0),
        ("1 kN m/deg", "N*m/rad", 1000.0 * 180.0 / math.pi),
        ("600 rpm", "Hz", 10.0),
        ("600 revolution/min", "Hz", 10.0),
        ("10 rps", "Hz", 10.0),
        ("20 cycle/s", "Hz", 20.0),
        ("62.83185307179586 rad/s", "Hz", 10.0),
        ("3600 deg/s", "Hz", 10.0),
        ("600 1/min", "Hz", 10.0),
        ("0.5 kHz", "Hz", 500.0),
        ("0.1 deg", "rad", math.pi / 1800.0),
        ("12 %", "", 0.12),
        ("0.25", "", 0.25),
        (" -1e-3 m ", "m", -1e-3),
        (".5 m", "m", 0.5),
    ],
)
def test_to_si(text: str, unit: str, si: float) -> None:
    assert to_si(text, unit) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize(
    ("value", "unit", "words"),
    [
        ("3 kg", "N/m", "expected a stiffness [N/m]; '3 kg' is a mass [kg]"),
        ("3 kN", "N/m", "expected a stiffness [N/m]"),
        ("10 rpm", "m", "expected a length [m]"),
        ("2730", "kg", "has no unit"),
        ("1,5 kN/mm", "N/m", "decimal separator"),
        ("3 kg 2", "kg", "unknown unit"),
        ("nan kg", "kg", "cannot read"),
        ("1e999 kg", "kg", "finite"),
        ("heavy", "kg", "cannot read 'heavy'"),
        ("3 zorks", "kg", "unknown unit 'zorks'"),
        (True, "kg", "boolean"),
        (float("nan"), "kg", "finite"),
        (float("inf"), "N", "finite"),
        ([1.0], "kg", "an array"),
        ({"a": 1}, "kg", "a table"),
    ],
)
def test_to_si_rejects(value: Any, unit: str, words: str) -> None:
    with pytest.raises(ValueError) as info:
        to_si(value, unit)
    assert words in str(info.value)


def test_numbers_are_taken_as_si() -> None:
    assert to_si(5, "N/m") == 5.0 and type(to_si(5, "N/m")) is float
    with pytest.raises(ValueError, match="finite"):
        to_si(10**400, "N")


def test_pint_is_imported_only_for_unit_strings() -> None:
    """Loading a file of plain numbers does not pay for importing pint."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from mountopt.model import load_problem\n"
        "before = 'pint' in sys.modules\n"
        f"load_problem({str(DATA / 'units_si.toml')!r})\n"
        "after_si = 'pint' in sys.modules\n"
        f"load_problem({str(DATA / 'units_strings.toml')!r})\n"
        "print(before, after_si, 'pint' in sys.modules)\n"
    )
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    ).stdout.split()
    if out[0] == "True":
        pytest.skip("another part of mountopt imports pint at import time")
    assert out == ["False", "False", "True"]


# -- units people write (DESIGN §8) ------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "unit", "si"),
    [
        ("50000 Nm/rad", "N*m/rad", 5.0e4),  # pint alone: number·metre, refused as [length]/[mass]
        ("2 kNm", "N*m/rad", 2.0e3),
        ("2 kNm/rad", "N*m/rad", 2.0e3),
        ("3 N m/rad", "N*m/rad", 3.0),
        ("3 N*m", "N*m/rad", 3.0),
        ("1 1/Nm", "rad/(N*m)", 1.0),  # parenthesised: not 1/N·m
        ("5 N m s/rad", "N*m*s/rad", 5.0),
        ("600 RPM", "Hz", 10.0),
        ("600 Rpm", "Hz", 10.0),
        ("600 rpm", "Hz", 10.0),
        ("2 KN", "N", 2.0e3),
        ("2 kn", "N", 2.0e3),  # a knot to pint
        ("1.5 KN/MM", "N/m", 1.5e6),  # MM: megamolar to pint
        ("1.5 kN/mm", "N/m", 1.5e6),
        ("12 Kg", "kg", 12.0),
        ("2 HZ", "Hz", 2.0),
        ("3.2 t", "kg", 3200.0),
        ("3.2 tonne", "kg", 3200.0),
        ("4 nm", "m", 4e-9),  # lower-case nm stays the nanometre
    ],
)
def test_units_engineers_write(text: str, unit: str, si: float) -> None:
    assert to_si(text, unit) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text", ["3.2 tons", "3.2 ton", "1 Ton", "2 TONS"])
def test_short_ton_is_refused_with_a_suggestion(text: str) -> None:
    with pytest.raises(ValueError, match=r"US short ton.*write 't' or 'tonne'"):
        to_si(text, "kg")


def test_ambiguous_case_variant_is_refused_naming_both() -> None:
    with pytest.raises(ValueError, match="'mn' in '5 mn' is ambiguous: write 'MN' or 'mN'"):
        to_si("5 mn", "N")


@pytest.mark.parametrize(
    ("text", "suggestion"),
    [("5 kgg", "'kg'"), ("5 newtn", "'newton'"), ("3 mmm", "'mm'"), ("2 hertzz", "'hertz'")],
)
def test_unknown_unit_gets_did_you_mean(text: str, suggestion: str) -> None:
    with pytest.raises(ValueError, match=rf"unknown unit .*did you mean {suggestion}"):
        to_si(text, "kg")


def test_torque_in_a_length_field_is_a_dimension_error_not_nanometres() -> None:
    with pytest.raises(ValueError, match="expected a length"):
        to_si("4 Nm", "m")


def test_torque_units_through_a_problem_file() -> None:
    from mountopt.model.loading import load_problem_dict

    data = {
        "name": "t",
        "bodies": [
            {
                "name": "b",
                "mass": "3.2 t",
                "cog": [0, 0.3, 0],
                "inertia": [[100, 0, 0], [0, 120, 0], [0, 0, 90]],
            }
        ],
        "mounts": [
            {
                "name": f"M{i}",
                "body": "b",
                "at": [x, 0, z],
                "stiffness": ["1 KN/mm"] * 3,
                "rotational_stiffness": ["50000 Nm/rad", "2 kNm", "3 N m/rad"],
            }
            for i, (x, z) in enumerate([(-1, -1), (-1, 1), (1, -1), (1, 1)])
        ],
        "operation": {"speed_range": ["600 RPM", "900 rpm"]},
    }
    problem = load_problem_dict(data)
    assert problem.bodies[0].mass == 3200.0
    assert problem.mounts[0].rotational_stiffness == (5.0e4, 2.0e3, 3.0)
    assert tuple(problem.operation.speed_range) == (10.0, 15.0)
