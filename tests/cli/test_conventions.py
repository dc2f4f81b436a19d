"""CLI conventions: --version, one-line usage errors (exit 2), flags, messages for common slips."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountopt.cli import app

ROOT = Path(__file__).resolve().parents[2]


def _run(*args: str) -> subprocess.CompletedProcess:
    """The real program, as a user runs it (python -m mountopt.cli)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "mountopt.cli", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        check=False,
    )


def test_version():
    import mountopt

    done = _run("--version")
    assert done.returncode == 0
    assert done.stdout.strip().startswith("mountopt ")
    assert done.stdout.strip().split()[-1][0].isdigit()
    assert mountopt.__version__


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["analyze", "--bogus", "x.toml"], "error: mountopt analyze: No such option: --bogus"),
        (["analyze"], "error: mountopt analyze: Missing argument"),
        (["bogus"], "error: mountopt: No such command 'bogus'"),
        (["catalog", "show"], "error: mountopt catalog show: Missing argument"),
    ],
)
def test_usage_error_is_one_line_on_stderr_exit_2(args, expected):
    done = _run(*args)
    assert done.returncode == 2
    assert done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(expected)
    assert "╭" not in done.stderr and "Traceback" not in done.stderr


def test_bad_option_value_is_one_line_exit_2():
    runner = CliRunner()
    done = runner.invoke(app, ["solve", str(ROOT / "problems" / "lathe.toml"), "--time-limit", "x"])
    assert done.exit_code == 2
    lines = [line for line in done.output.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: mountopt solve: Invalid value")


@pytest.mark.parametrize("command", ["analyze", "solve", "sweep", "compare", "calibrate"])
def test_json_is_shown_as_a_flag(command):
    done = CliRunner().invoke(app, [command, "--help"])
    assert done.exit_code == 0
    line = next(line for line in done.output.splitlines() if line.strip().startswith("--json"))
    assert "<bool>" not in line and "BOOLEAN" not in line


def test_empty_file_says_so_and_lists_every_missing_key(tmp_path):
    path = tmp_path / "empty.toml"
    path.write_text("")
    done = CliRunner().invoke(app, ["analyze", str(path)])
    assert done.exit_code == 2
    assert "the file is empty: required keys are missing: name, bodies, mounts" in done.output
    assert "more problem" not in done.output


def test_single_brackets_for_an_array_of_tables_get_a_hint(tmp_path):
    path = tmp_path / "single.toml"
    path.write_text(
        'name = "x"\n[[bodies]]\nname = "b"\nmass = 3.0\ncog = [0, 0, 0]\n'
        "inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
        '[mounts]\nname = "M1"\nbody = "b"\nat = [0, 0, 0]\nstiffness = [1, 1, 1]\n'
    )
    done = CliRunner().invoke(app, ["analyze", str(path)])
    assert done.exit_code == 2
    assert "mounts: expected an array of tables" in done.output
    assert "write [[mounts]] (double brackets)" in done.output


def test_infeasible_solve_says_its_reason_once_and_counts_right():
    done = CliRunner().invoke(app, ["solve", str(ROOT / "problems" / "lathe.toml")])
    assert done.exit_code == 0
    text = done.stdout
    assert text.count("cannot be met together") == 1
    assert "relax:" in text
    assert " 1 designs" not in text and " 1 isolated designs" not in text


def test_solve_says_mirror_images_are_counted_once():
    done = CliRunner().invoke(app, ["solve", str(ROOT / "problems" / "lathe-select.toml")])
    assert done.exit_code == 0
    assert "mirror image counted once" in " ".join(done.stdout.split())


def test_an_operation_list_entry_without_a_name_is_named(tmp_path):
    # [[operation]] is a list of named operating ranges (issue 18), so no "single brackets"
    # hint: the missing name is the fault.
    path = tmp_path / "double.toml"
    path.write_text(
        'name = "x"\n[[bodies]]\nname = "b"\nmass = 3.0\ncog = [0, 0, 0]\n'
        "inertia = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
        '[[mounts]]\nname = "M1"\nbody = "b"\nat = [0, 0, 0]\nstiffness = [1, 1, 1]\n'
        "[[operation]]\nspeed_range = [1, 2]\n"
    )
    done = CliRunner().invoke(app, ["analyze", str(path)])
    assert done.exit_code == 2
    assert "operation[0].name" in done.output
    assert "each [[operation]] entry needs a name" in done.output
