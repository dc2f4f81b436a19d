"""Every bad problem and catalogue file fails with an InputError naming the file and field.

Each fixture's first line is ``# expect: <field path>``; optional further lines
``# expect-file: <path relative to the fixture>`` (the file the error must name, if not the
fixture itself) and ``# expect-message: <substring of the message>``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mountopt.model import InputError, load_catalogs, load_problem

from ..fuzz.properties import NOISE

HERE = Path(__file__).parent
BAD_PROBLEMS = sorted((HERE / "bad_problems").glob("*.toml"))
BAD_CATALOGS = sorted((HERE / "bad_catalogs").glob("*.toml"))


def expectations(path: Path) -> dict[str, str]:
    """Read the ``# expect...:`` header lines of a fixture."""
    found = {}
    for raw in path.read_bytes().splitlines():
        line = raw.decode("ascii", errors="replace")
        if not line.startswith("# expect"):
            break
        key, _, value = line[2:].partition(":")
        found[key.strip()] = value.strip()
    assert "expect" in found, f"{path.name} has no '# expect:' first line"
    return found


def check(err: InputError, fixture: Path, default_file: Path) -> None:
    expected = expectations(fixture)
    assert err.field == expected["expect"], str(err)
    named = fixture.parent / expected["expect-file"] if "expect-file" in expected else default_file
    assert Path(err.file).resolve() == named.resolve(), str(err)
    assert str(err) == (
        f"{err.file}: {err.field}: {err.message}" if err.field else f"{err.file}: {err.message}"
    )
    if "expect-message" in expected:
        assert expected["expect-message"] in err.message, str(err)
    for noise in NOISE:  # the fuzzer's list of what leaks from pydantic
        assert noise not in str(err), str(err)


def test_enough_fixtures() -> None:
    assert len(BAD_PROBLEMS) >= 25
    assert len(BAD_CATALOGS) >= 10


@pytest.mark.parametrize("fixture", BAD_PROBLEMS, ids=lambda p: p.stem)
def test_bad_problem(fixture: Path) -> None:
    with pytest.raises(InputError) as info:
        load_problem(fixture)
    check(info.value, fixture, fixture)


@pytest.mark.parametrize("fixture", BAD_CATALOGS, ids=lambda p: p.stem)
def test_bad_catalog_direct(fixture: Path) -> None:
    with pytest.raises(InputError) as info:
        load_catalogs([fixture])
    check(info.value, fixture, fixture)


@pytest.mark.parametrize("fixture", BAD_CATALOGS, ids=lambda p: p.stem)
def test_bad_catalog_through_problem(fixture: Path, tmp_path: Path) -> None:
    problem = tmp_path / "problem.toml"
    problem.write_text(
        f"""name = "uses a bad catalogue"
catalogs = [{str(fixture)!r}]

[[bodies]]
name = "block"
box = {{ size = [1.0, 0.5, 0.5], center = [0.0, 0.25, 0.0] }}
density = 7800.0

[[mounts]]
name = "M1"
body = "block"
at = [0.0, 0.0, 0.0]
stiffness = [1e5, 1e5, 1e5]
"""
    )
    with pytest.raises(InputError) as info:
        load_problem(problem)
    check(info.value, fixture, fixture)
