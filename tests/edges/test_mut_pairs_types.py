"""Mirror pairs whose mounts offer different types: exit code 2, one message naming the file
and ``design.pairs[i]`` (``optimize/space.design_space``; issue 19).

The loader accepts such a file (``analyze`` reads no pairs); ``design_space`` refuses it for
``solve`` and ``sweep``. No test had built one: the InputError's label and its message, each
replaced by None (mutmut_55, _57), passed. Reference: the shipped lathe-select problem, whose
pair M1 = M4 is broken by dropping one type from M4's list.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountopt.cli import app

ROOT = Path(__file__).resolve().parents[2]
LATHE = ROOT / "problems" / "lathe-select.toml"
DROPPED = "ES 3x50 / 70 ShA"


def _broken_pair(tmp_path: Path) -> Path:
    text = LATHE.read_text(encoding="utf-8")
    text = text.replace('"../catalogs/', f'"{(ROOT / "catalogs").as_posix()}/')
    blocks = text.split("[[mounts]]")
    m4 = next(i for i, b in enumerate(blocks) if re.search(r'^name = "M4"', b, re.M))
    full = blocks[m4]
    assert f', "{DROPPED}"]' in full  # the last of M4's types
    blocks[m4] = full.replace(f', "{DROPPED}"]', "]")
    path = tmp_path / "lathe-broken-pair.toml"
    path.write_text("[[mounts]]".join(blocks), encoding="utf-8")
    return path


@pytest.mark.parametrize("command", ["solve", "sweep"])
def test_a_pair_of_mounts_with_different_types_is_refused_with_file_and_field(tmp_path, command):
    path = _broken_pair(tmp_path)
    out = tmp_path / "out.csv"
    args = (
        [command, str(path), "--json"]
        if command == "solve"
        else [command, str(path), "-o", str(out)]
    )
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    assert result.stdout == ""  # no partial document
    assert not out.exists()  # no partial output file
    message = result.stderr.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in message, message
    assert message.startswith(f"error: {path}: design.pairs[0]: "), message
    assert "mounts 'M1' and 'M4' must offer the same types to be paired" in message
    assert DROPPED in message  # the two lists are shown, M1's with the type M4 lacks
