"""Shared helpers of the library API tests: paths, the CLI in-process, a small TOML writer."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import mountopt
from mountopt.cli import app

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = ROOT / "problems"
LATHE = PROBLEMS / "lathe.toml"
LATHE_SELECT = PROBLEMS / "lathe-select.toml"


def cli_json(*args: str | Path) -> dict[str, Any]:
    """Run ``mountopt ARGS --json`` in-process and return its one JSON document."""
    result = CliRunner().invoke(app, [*map(str, args), "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def cli_error(*args: str | Path) -> tuple[int, str]:
    """Exit code and stderr of a failing ``mountopt ARGS``."""
    result = CliRunner().invoke(app, list(map(str, args)))
    return result.exit_code, result.stderr


def edited_copy(source: Path, tmp_path: Path, edit) -> Path:
    """A problem file with its text edited by `edit`, catalogue paths made absolute."""
    text = source.read_text().replace('"../catalogs/', f'"{ROOT / "catalogs"}/')
    out = tmp_path / f"edited-{source.name}"
    out.write_text(edit(text))
    return out


def set_in_mount(text: str, name: str, key: str, line: str) -> str:
    """Replace (or add) the line ``key = ...`` in the [[mounts]] table of mount `name`."""
    start = text.index(f'name = "{name}"')
    end = text.find("\n[", start)
    end = len(text) if end < 0 else end
    block = text[start:end]
    pattern = re.compile(rf"^{key} = .*$", re.MULTILINE)
    block = pattern.sub(line, block) if pattern.search(block) else block.rstrip() + f"\n{line}\n\n"
    return text[:start] + block + text[end:]


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        if isinstance(value, float) and not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string uses JSON's escapes
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML form for {value!r}")


def to_toml(data: dict[str, Any]) -> str:
    """A TOML document of plain data, every top-level value written inline."""
    return "".join(f"{json.dumps(key)} = {_value(value)}\n" for key, value in data.items())


@pytest.fixture(scope="session")
def lathe() -> mountopt.Problem:
    return mountopt.load_problem(LATHE)


@pytest.fixture(scope="session")
def lathe_select() -> mountopt.Problem:
    return mountopt.load_problem(LATHE_SELECT)
