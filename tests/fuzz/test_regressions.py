"""The corpus of failures the fuzzing found, each as its minimal example written out.

Every test names the fuzz target that found the failure and what went wrong before the fix
(see the "Fuzzing report" of ``tests/README.md``). Inputs that hung or exhausted the memory of
the unfixed loader run in a subprocess with a timeout and a memory limit, so that a regression
fails the test instead of hanging the test run.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mountopt.model import InputError, load_catalogs, load_problem
from mountopt.model.units import to_si

from .properties import REPO, check_input_error

ES = str(REPO / "catalogs" / "es.toml")


def one_body(
    name: str,
    body: str,
    mass: str,
    cog: str,
    inertia: str,
    mounts: list[tuple[str, str, str]],
    tail: str = "",
) -> str:
    """A problem file of one body on mounts, as text: every value as written in TOML
    (strings quoted), each mount ``(name, at, stiffness)``; `tail` follows the mounts."""
    lines = ["name = " + name, "[[bodies]]", "name = " + body, "mass = " + mass]
    lines += ["cog = " + cog, "inertia = " + inertia]
    for mount, at, stiffness in mounts:
        lines += ["[[mounts]]", "name = " + mount, "body = " + body, "at = " + at]
        lines.append("stiffness = " + stiffness)
    return "\n".join(lines) + "\n" + tail


UNIT = "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]"
ORIGIN = "[0.0, 0.0, 0.0]"
BLOCK = one_body('"block"', '"b"', "1.0", ORIGIN, UNIT, [('"M"', ORIGIN, "[1.0, 1.0, 1.0]")])
"""A valid one-body problem; tests append to it or replace parts of it."""

CATALOG = """family = "F"
[[types]]
name = "a"
stiffness = [1.0, 1.0, 1.0]
source = "s"
"""


TYPED = BLOCK.replace("stiffness = [1.0, 1.0, 1.0]", 'type = "a"')
"""The block on one mount of catalogue type ``a``."""


def _problem_error(tmp_path: Path, content: str | bytes, name: str = "p.toml") -> InputError:
    path = tmp_path / name
    if isinstance(content, str):
        content = content.encode("utf-8")
    path.write_bytes(content)
    with pytest.raises(InputError) as info:
        load_problem(path)
    files = {str(path): "toml"}
    if info.value.file != str(path):
        files[info.value.file] = "toml"
    check_input_error(info.value, files)
    return info.value


def _catalog_error(tmp_path: Path, content: str) -> InputError:
    path = tmp_path / "c.toml"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_catalogs([path])
    check_input_error(info.value, {str(path): "toml"})
    return info.value


# --- problem_random_document ------------------------------------------------------------


@pytest.mark.parametrize(
    "value",
    [
        "[" * 1000 + "]" * 1000,
        "{a = " * 3000 + "1" + "}" * 3000,
        "[{a = " * 2000 + "1" + "}]" * 2000,
    ],
    ids=["arrays-1000", "inline-tables-3000", "arrays-of-tables-2000"],
)
def test_deep_nesting_is_a_toml_error(tmp_path: Path, value: str) -> None:
    """Was: RecursionError out of tomllib (traceback)."""
    err = _problem_error(tmp_path, f"name = {value}\n")
    assert err.field == "line 1"
    assert "nested more than 100 deep" in err.message


def test_nesting_of_100_is_read(tmp_path: Path) -> None:
    """The limit leaves real files alone: 100 levels are parsed (and then rejected by type)."""
    err = _problem_error(tmp_path, "name = " + "[" * 100 + "]" * 100 + "\n")
    assert err.field == "name"


def test_vertical_as_array(tmp_path: Path) -> None:
    """Was: TypeError "unhashable type: 'list'" from the default-axes pre-validator."""
    err = _problem_error(tmp_path, "name = []\nvertical = []\n")
    assert err.field == "name"
    assert "expected a string" in err.message


def test_integer_of_5000_digits(tmp_path: Path) -> None:
    """Was: ValueError "Exceeds the limit (4300 digits)" out of tomllib."""
    err = _problem_error(tmp_path, 'vertical = "y"\nname = ' + "9" * 5000 + "\n")
    assert err.field == "line 2"
    assert "too many digits" in err.message


def test_hexadecimal_integer_of_5000_digits(tmp_path: Path) -> None:
    """Was: ValueError from printing the integer into the error message."""
    err = _problem_error(tmp_path, "name = 0x" + "f" * 5000 + "\n")
    assert err.field == "name"
    assert "an integer of about 6021 digits" in err.message


# --- catalog_mutation --------------------------------------------------------------------


def test_empty_key_is_named(tmp_path: Path) -> None:
    """Was: an unknown key ``""`` gave an empty field, as if the whole file were at fault."""
    err = _catalog_error(tmp_path, '"" = 1\n' + CATALOG)
    assert err.field == '""'
    assert err.message.startswith("unknown key")


def test_key_with_newline_is_quoted(tmp_path: Path) -> None:
    """A key with a newline gave a message of two lines; it is quoted and escaped."""
    err = _catalog_error(tmp_path, '"a\\nb" = 1\n' + CATALOG)
    assert err.field == '"a\\u000ab"'
    assert len(str(err).splitlines()) == 1


def test_long_string_is_cut_in_the_message(tmp_path: Path) -> None:
    """Was: an 828-character message repeating a whole ``source`` text."""
    err = _catalog_error(tmp_path, f'schema_version = "{"x" * 1000}"\n' + CATALOG)
    assert err.field == "schema_version"
    assert len(err.message) < 150 and "..." in err.message


# --- problem_generated -------------------------------------------------------------------


def test_inertia_near_float_max_without_numpy_warning(tmp_path: Path) -> None:
    """Was: numpy "overflow encountered in add" (a RuntimeWarning on stderr) in the check."""
    content = BLOCK.replace("[[1.0, 0.0, 0.0]", "[[1e308, 0.0, 0.0]")
    err = _problem_error(tmp_path, content)  # pytest turns any warning into an error
    assert err.field == "bodies[0].inertia"
    assert "triangle inequality" in err.message


def test_axes_near_float_max_without_numpy_warning(tmp_path: Path) -> None:
    """The same overflow in the orthonormality check of ``axes``."""
    content = BLOCK + "axes = [[1e308, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n"
    err = _problem_error(tmp_path, content)
    assert err.field == "mounts[0].axes"


# --- hostile_paths -----------------------------------------------------------------------


def test_nul_in_the_problem_path(tmp_path: Path) -> None:
    """Was: ValueError "embedded null byte" out of ``load_problem``."""
    path = tmp_path / "cat\x00.toml"
    with pytest.raises(InputError) as info:
        load_problem(path)
    assert info.value.field == ""
    assert str(info.value).isprintable() and "\\x00" in str(info.value)


@pytest.mark.parametrize(
    ("where", "suffix"),
    [
        ("catalogs", 'catalogs = ["cat\\u0000.toml"]\n'),
        (
            "floor_excitations[0].spectrum_file",
            '[[floor_excitations]]\nname = "f"\ndirection = [0.0, 1.0, 0.0]\n'
            'spectrum_file = "cat\\u0000.toml"\nquantity = "velocity"\n',
        ),
    ],
    ids=["catalog", "spectrum"],
)
def test_nul_in_a_referenced_path(tmp_path: Path, where: str, suffix: str) -> None:
    """Was: a message with a raw NUL character (the resolved path) in it."""
    body = suffix + BLOCK if where == "catalogs" else BLOCK + suffix
    err = _problem_error(tmp_path, body)
    assert err.field == ("catalogs[0]" if where == "catalogs" else where)
    assert "control character" in err.message


def test_catalog_name_too_long(tmp_path: Path) -> None:
    """Was: OSError "File name too long" out of ``Path.is_dir``."""
    err = _problem_error(tmp_path, f'catalogs = ["{"a" * 300}"]\n' + BLOCK)
    assert err.field == "catalogs[0]"
    assert "File name too long" in err.message


# --- found while writing the strategies (they hung the unfixed loader) --------------------


def _limited() -> None:  # pragma: no cover - runs in the child process
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))


def _run_isolated(code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=cwd,
        preexec_fn=_limited,
        check=False,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )


LOAD_AND_PRINT = """
from mountopt.model import InputError, load_problem
try:
    load_problem("p.toml")
except InputError as err:
    print(err)
"""
"""The child's program: load ``p.toml`` and print the one-line error."""


@pytest.mark.parametrize("target", ["fifo", "/dev/zero"])
def test_catalog_that_never_ends(tmp_path: Path, target: str) -> None:
    """Was: a FIFO blocked forever in ``open``; ``/dev/zero`` was read until memory ran out."""
    os.mkfifo(tmp_path / "fifo")
    (tmp_path / "p.toml").write_text(f'catalogs = ["{target}"]\n' + BLOCK, encoding="utf-8")
    done = _run_isolated(
        LOAD_AND_PRINT,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == (
        f"p.toml: catalogs[0]: catalogue {target!r} is not a regular file (a device or FIFO)"
    )


def test_problem_file_that_is_a_fifo(tmp_path: Path) -> None:
    """The problem file itself: refused before it is opened."""
    os.mkfifo(tmp_path / "p.toml")
    done = _run_isolated(
        LOAD_AND_PRINT,
        tmp_path,
    )
    assert done.stdout.strip() == "p.toml: is not a regular file (a device, FIFO or socket)"


def test_unit_exponent_tower(tmp_path: Path) -> None:
    """Was: pint evaluating ``10**10**10`` for ``"1 m**(10**10**10)"``: no end."""
    done = _run_isolated(
        """
        from mountopt.model.units import to_si
        try:
            to_si("1 m**(10**10**10)", "N/m")
        except ValueError as err:
            print(err)
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert "a number in a unit may only be a small exponent" in done.stdout


def test_unit_exponent_overflow() -> None:
    """Was: OverflowError (not a ValueError) out of pint for ``"1 kN/mm**1e10"``."""
    with pytest.raises(ValueError, match="small exponent"):
        to_si("1 kN/mm**1e10", "N/m")


def test_unit_string_too_long() -> None:
    """A unit string of 10^5 characters is refused by its length, not parsed."""
    with pytest.raises(ValueError, match="at most 100 characters"):
        to_si("1 " + "m*" * 50_000 + "m", "m")


# --- found by the properties (finite model, finite derived values) -----------------------


def test_parallel_count_beyond_float(tmp_path: Path) -> None:
    """Was: OverflowError "int too large to convert to float" for a count of 10^400."""
    content = CATALOG + '[[types]]\nname = "b"\nparallel = {type = "a", count = 1' + "0" * 400
    err = _catalog_error(tmp_path, content + '}\nsource = "s"\n')
    assert err.field == "types[1].parallel.count"


def test_parallel_stiffness_overflow(tmp_path: Path) -> None:
    """Was: a type with infinite stiffness (2 x 1e308) loaded as valid."""
    content = CATALOG.replace("[1.0, 1.0, 1.0]", "[1e308, 1.0, 1.0]")
    parallel = '[[types]]\nname = "b"\nparallel = {type = "a", count = 2}\nsource = "s"\n'
    err = _catalog_error(tmp_path, content + parallel)
    assert err.field == "types[1].parallel.count"
    assert "not finite" in err.message


@pytest.mark.parametrize(
    ("density", "size"), [("1e308", "10.0"), ("1e-300", "1e-10")], ids=["overflow", "underflow"]
)
def test_box_mass_not_finite(tmp_path: Path, density: str, size: str) -> None:
    """Was: a box of infinite (or zero) mass loaded as valid; the analysis then failed."""
    body = (
        f'name = "x"\n[[bodies]]\nname = "b"\ndensity = {density}\n'
        f"box = {{size = [{size}, {size}, {size}], center = [0.0, 0.0, 0.0]}}\n"
    )
    err = _problem_error(tmp_path, body + BLOCK[BLOCK.index("[[mounts]]") :])
    assert err.field == "bodies[0].density"
    assert "not finite positive numbers" in err.message


# --- the hostile paths of the brief: decided behaviour ------------------------------------


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """``prob/`` with a catalogue, a directory and links of every kind."""
    prob = tmp_path / "prob"
    prob.mkdir()
    (prob / "cat.toml").write_text(CATALOG, encoding="utf-8")
    (tmp_path / "outside.toml").write_text(CATALOG, encoding="utf-8")
    (prob / "dir").mkdir()
    (prob / "empty.toml").write_bytes(b"")
    for name, target in (
        ("link-dir", "dir"),
        ("dangling", "missing.toml"),
        ("loop-a", "loop-b"),
        ("loop-b", "loop-a"),
        ("link-cat", "cat.toml"),
    ):
        os.symlink(target, prob / name)
    return prob


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("dir", "is a directory"),
        ("link-dir", "is a directory"),
        ("dangling", "not found: 'dangling' ({prob}/dangling) (a broken symbolic link)"),
        ("loop-a", "Too many levels of symbolic links"),
        ("p.toml", "is this problem file itself"),
        ("empty.toml", None),
        ("/etc/passwd", None),
        ("../../../../../../../../../../etc/passwd", None),
        ("cat.toml/x", "not found"),
    ],
)
def test_hostile_catalog_paths(folder: Path, entry: str, message: str | None) -> None:
    """Each is one InputError naming a file and a field (no traceback, no hang)."""
    path = folder / "p.toml"
    path.write_text(f"catalogs = [{entry!r}]\n" + TYPED, encoding="utf-8")
    with pytest.raises(InputError) as info:
        load_problem(path)
    err = info.value
    check_input_error(err, {str(path): "toml", os.path.normpath(folder / entry): "toml"})
    if message is not None:
        assert err.file == str(path) and err.field == "catalogs[0]", str(err)
        assert message.format(prob=folder) in err.message, str(err)


@pytest.mark.parametrize("entry", ["link-cat", "../outside.toml", "{prob}/cat.toml"])
def test_catalog_outside_the_folder_or_through_a_link_loads(folder: Path, entry: str) -> None:
    """Paths are relative to the problem file and may leave its folder (``../catalogs``)."""
    path = folder / "p.toml"
    entry = entry.format(prob=folder)
    path.write_text(f"catalogs = [{entry!r}]\n" + TYPED, encoding="utf-8")
    assert load_problem(path).mount_properties("M").stiffness == (1.0, 1.0, 1.0)


def test_cli_one_line_for_a_multiline_exception_message() -> None:
    """An exception text with newlines (numpy's, scipy's) is written as one line."""
    from mountopt.cli.command import one_line

    assert one_line(ValueError("first\n  second\n")) == "first second"
    assert one_line(ValueError("")) == "ValueError"


# --- found and NOT fixed here (outside mountopt/model and mountopt/cli/) -----------------

HANGING_MOUNT = one_body(
    '"a 1e308 N/m mount 0.4 m from the centre of mass"',
    '"b"',
    "1000.0",
    "[0.0, 0.0, 1.4]",
    UNIT,
    [('"M1"', ORIGIN, "[1e5, 1e5, 1e5]"), ('"M2"', "[0.0, 0.0, 1.0]", "[1e308, 0.0, 0.0]")],
    '[analysis]\ndofs = ["ry"]\npoints = 2\n',
)
"""Minimal form (by hand) of the hang ``problem_generated`` found in the 10k run."""


def test_analyze_of_an_overflowing_mount_stiffness_ends(tmp_path: Path) -> None:
    """A valid file: ``analyze`` must end, with one line naming the fault, not hang.

    Found by the 10k fuzz run (F15): the stiffness overflowed to inf and ``pinv`` never
    returned; the assembly now refuses non-finite matrices with a message. Since issue 15
    (item 16) that is the model's fault: exit 2, as in ``solve`` and ``sweep``. The timeout
    is for a hang, not for speed: the interpreter's start alone takes seconds on a loaded
    machine.
    """
    path = tmp_path / "p.toml"
    path.write_text(HANGING_MOUNT, encoding="utf-8")
    done = _cli("analyze", str(path), "--json", timeout=60)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr


# --- issue 15: bounded resources (items 10, 11, 13) and quoting (item 15) ------------------


def test_dotted_keys_50000_deep_are_refused_before_parsing(tmp_path: Path) -> None:
    """Was: 14.4 GB and 83 s for a 100 KB file; the depth scan counted brackets only."""
    (tmp_path / "p.toml").write_text("a." * 50_000 + "b = 1\n" + BLOCK, encoding="utf-8")
    done = _run_isolated(
        """
        import time
        from mountopt.model import InputError, load_problem
        start = time.perf_counter()
        try:
            load_problem("p.toml")
        except InputError as err:
            print(err)
        print(time.perf_counter() - start < 5.0)
        """,
        tmp_path,
    )
    lines = done.stdout.strip().splitlines()
    assert lines[0] == (
        "p.toml: line 1: invalid TOML: arrays, inline tables and dotted keys nested more "
        "than 100 deep"
    ), done.stderr
    assert lines[1] == "True"


@pytest.mark.parametrize(
    ("text", "refused"),
    [
        ("a.b.c.d = 1\n", False),
        ("[" + ".".join(["t"] * 99) + "]\nk = 1\n", False),
        ("[" + ".".join(["t"] * 102) + "]\nk = 1\n", True),
        ("x = {" + ".".join(["t"] * 60) + " = {" + ".".join(["u"] * 45) + " = 1}}\n", True),
        ("x = [1.5, 2.5, {a.b = 3.25}]\ny = 'a.b.c'\n", False),
    ],
)
def test_dotted_key_depth_adds_to_nesting(text: str, refused: bool) -> None:
    from mountopt.model.loading import _too_deep

    # Each dot is a level: 101 dots > 100; 1 + 59 + 1 + 44 = 105 > 100; float dots do not count.
    assert (_too_deep(text, 100) is not None) == refused


@pytest.mark.parametrize("target", ["fifo", "/dev/zero", "big"])
def test_every_data_file_is_a_bounded_regular_file(tmp_path: Path, target: str) -> None:
    """Was: ``--measured`` from a FIFO hung, from /dev/zero a MemoryError traceback; a 1 GB
    spectrum CSV used 9.5 GB. Each is refused by name before it is read (2 GB address limit).
    """
    os.mkfifo(tmp_path / "fifo")
    with open(tmp_path / "big", "wb") as fh:
        fh.truncate(17 * 2**20)  # sparse: over the 16 MiB cap without using the disk
    done = _run_isolated(
        f"""
        from mountopt.model import InputError
        from mountopt.model.loading import read_spectrum_csv
        from mountopt.measured import read_measured
        for read in (read_spectrum_csv, read_measured):
            for name in ("{target}.csv", "{target}") if read is read_measured else ("{target}",):
                try:
                    read(name if "{target}" != "/dev/zero" else "/dev/zero")
                except InputError as err:
                    print(err)
        """,
        tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip(), done.stderr
    for line in done.stdout.strip().splitlines():
        assert (
            ("not a regular file" in line)
            or ("too large" in line)
            or ("unknown kind" in line)
            or ("file not found" in line)
        ), line


def test_a_secret_line_of_an_arbitrary_file_is_not_quoted(tmp_path: Path) -> None:
    """Was: about 60 characters of the bad line quoted, from any file ``spectrum_file``
    named. Now a file that does not read as a spectrum only has its line named, and a
    spectrum's bad line is quoted to at most 24 printable characters."""
    from mountopt.model.loading import read_spectrum_csv

    secret = tmp_path / "secret"
    secret.write_text("root:x:0:0:root:/root:/bin/bash\n1 2\nhunter2-password-line\n")
    with pytest.raises(InputError) as err:
        read_spectrum_csv(secret)
    assert "hunter2" not in str(err.value) and "root" not in err.value.message
    assert err.value.field == "line 3"
    spectrum = tmp_path / "s.csv"
    spectrum.write_text("f,v\n1,2\n2,3\n3,\x1b[2J" + "x" * 100 + "\n")
    with pytest.raises(InputError) as err:
        read_spectrum_csv(spectrum)
    assert err.value.field == "line 4" and "\x1b" not in str(err.value)
    assert "x" * 25 not in str(err.value) and "…" in str(err.value)


def _uff(path: Path, channels: int = 4) -> None:
    from ..report.uff_sets import dataset, write

    write(
        path,
        [
            dataset(rsp_ent_name=f"M{i}", rsp_node=i, ordinate_axis_units_lab="m")
            for i in range(1, channels + 1)
        ],
    )


def test_truncated_universal_files_are_refused(tmp_path: Path) -> None:
    """Was: a truncated UFF accepted and compared on 1 of 4 channels, exit 0."""
    from mountopt.measured import MeasuredDataError, read_uff58

    whole = tmp_path / "whole.uff"
    _uff(whole)
    assert len(read_uff58(whole).frfs) == 4
    data = whole.read_bytes()
    for cut in (0.3, 0.55, 0.8, 0.97):
        part = tmp_path / f"cut{cut}.uff"
        part.write_bytes(data[: int(len(data) * cut)])
        with pytest.raises(MeasuredDataError, match=r"truncated|incomplete|cannot read"):
            read_uff58(part)
    # a dataset whose data lines were removed but that is delimited again
    lines = data.decode().splitlines(keepends=True)
    ends = [i for i, line in enumerate(lines) if line.strip() == "-1"]
    short = lines[: ends[1] - 5] + lines[ends[1] :]  # drop data lines of the first dataset
    clipped = tmp_path / "short.uff"
    clipped.write_text("".join(short))
    with pytest.raises(MeasuredDataError, match=r"incomplete|cannot read"):
        read_uff58(clipped)


HOSTILE_NAMES = one_body(
    '"lathe <script>alert(1)</script>\\n| x | \\u001b]0;pwned\\u0007\\u001b[2J"',
    '"box\\u001b[31m"',
    "400.0",
    "[0.0, 0.3, 0.0]",
    "[[40.0, 0, 0], [0, 60.0, 0], [0, 0, 40.0]]",
    [
        ('"M1 <b>|\\nrow"', "[-0.4, 0.0, -0.3]", "[2e5, 5e5, 2e5]"),
        ('"M2"', "[0.4, 0.0, -0.3]", "[2e5, 5e5, 2e5]"),
        ('"M3"', "[0.0, 0.0, 0.4]", "[2e5, 5e5, 2e5]"),
    ],
    """[analysis]
band = [0.5, 20.0]
points = 5
[[excitations]]
name = "f<script>"
body = "box\\u001b[31m"
at = [0.1, 0.2, 0.05]
direction = [0.0, 1.0, 0.0]
amplitude = 50.0
""",
)


def _cli(*args: str, timeout: float) -> subprocess.CompletedProcess[str]:
    """``python -m mountopt.cli ARGS`` from the repository, output captured as text."""
    return subprocess.run(
        [sys.executable, "-m", "mountopt.cli", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        check=False,
    )


def test_names_are_escaped_in_report_md_and_on_the_terminal(tmp_path: Path) -> None:
    """Was: report.md embedded names raw (``<script>``, newlines breaking table rows), and
    the terminal obeyed escape sequences from the problem's name (clear screen, window
    title)."""
    path = tmp_path / "p.toml"
    path.write_text(HOSTILE_NAMES, encoding="utf-8")
    done = _cli("analyze", str(path), timeout=120)
    assert done.returncode == 0, done.stderr
    for stream in (done.stdout, done.stderr):
        assert "\x1b" not in stream and "\x07" not in stream
    assert "\\x1b[2J" in done.stdout  # shown as written, not obeyed
    done = _cli("report", str(path), "--out", str(tmp_path / "r"), "--formats", "md", timeout=300)
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "r" / "report.md").read_text(encoding="utf-8")
    assert "<script>" not in text and "<b>" not in text and "\x1b" not in text
    assert "&lt;script&gt;" in text
    rows = [line for line in text.splitlines() if line.startswith("|")]
    assert rows and all(line.endswith("|") for line in rows)  # no row broken by a newline
    mount_rows = [line for line in rows if "M1" in line]
    assert mount_rows and all("\\\\n" in line or "\\n" in line for line in mount_rows)


@pytest.mark.parametrize(
    "example",
    [
        # F16, F17 of the issue-15 follow-up run (seed 151216): one mount under a box of
        # 10⁹–10¹⁰ kg with 10⁻⁷ kg m²; the Gram matrix of the free rotations had negative
        # computed eigenvalues (nan shapes, then "array must not contain infs or NaNs"), and
        # the projected mass of their complement was indefinite (LinAlgError from eigh)
        ("point", [0.0, 0.015625] + [0.0] * 10, 9.0, -7.0),
        ("point", [0.0] * 12, 9.951736739188169, -6.713693929747584),
    ],
)
def test_degenerate_model_of_extreme_mass_spread(workspace, example) -> None:
    from .degenerate import run_degenerate_model

    assert run_degenerate_model(workspace, example) == "3 free"


@pytest.mark.parametrize("value", ["J1", 5, True])
def test_operation_that_is_not_a_table_is_named_without_pydantic_words(value) -> None:
    # F18 of the issue-15 follow-up run (problem_mutation): `operation = 'J1'` was reported at
    # `operation."function-after[_check(), Operation]"`, pydantic's name of a union member.
    from mountopt.model.loading import load_problem_dict

    from ..edges.machines import machine_dict

    data = machine_dict()
    data["operation"] = value
    with pytest.raises(InputError) as caught:
        load_problem_dict(data)
    message = str(caught.value)
    assert ": operation: expected a table or an array of tables, got " in message
    assert "function-after" not in message
