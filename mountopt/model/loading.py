"""Reading problem and catalogue files: TOML, validation, catalogue resolution.

All file access of :mod:`mountopt.model` is here. Every failure is an
:class:`~mountopt.model.errors.InputError` naming the file and the field.
"""

from __future__ import annotations

import math
import os
import re
import stat
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from mountopt.model.catalog import Catalog
from mountopt.model.errors import InputError, from_validation_error, printable, show
from mountopt.model.plausibility import check_connected
from mountopt.model.problem import LOADER_CONTEXT, Problem, bind_catalog
from mountopt.model.shipped import is_catalog_name, shipped_catalogs

__all__ = ["load_catalog", "load_catalogs", "load_problem", "load_problem_dict", "read_toml"]

PathLike = str | os.PathLike[str]

_TOML_POSITION = re.compile(
    r"^(?P<msg>.*?) \(at (?:line (?P<line>\d+), column (?P<col>\d+)|"
    r"(?P<end>end of document))\)$",
    re.DOTALL,
)


def read_toml(path: PathLike) -> dict[str, Any]:
    """Read a TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    InputError
        If the file does not exist, is a directory or not a regular file (a device, a FIFO),
        is larger than :data:`MAX_FILE_BYTES`, cannot be read, is not UTF-8 or is not valid
        TOML (then ``field`` is ``"line N"``; arrays and inline tables nested deeper than
        :data:`MAX_NESTING` are refused there too).
    """
    label = str(path)
    raw = _read_file(label)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise InputError(
            label,
            f"line {line}",
            f"not UTF-8 text (byte 0x{raw[exc.start]:02x}); save the file as UTF-8",
        ) from None
    deep = _too_deep(text, MAX_NESTING)
    if deep is not None:
        raise InputError(
            label,
            f"line {deep}",
            f"invalid TOML: arrays, inline tables and dotted keys nested more than "
            f"{MAX_NESTING} deep",
        )
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = _TOML_POSITION.match(str(exc))
        if match is None:
            raise InputError(label, "", f"invalid TOML: {exc}") from None
        where = "end of document" if match["end"] else f"line {match['line']}"
        column = "" if match["end"] else f" (column {match['col']})"
        raise InputError(label, where, f"invalid TOML: {match['msg']}{column}") from None
    except ValueError:  # an integer longer than Python converts (4300 digits)
        long = _LONG_INTEGER.search(text)
        where = f"line {text.count(chr(10), 0, long.start()) + 1}" if long else ""
        raise InputError(label, where, "invalid TOML: an integer with too many digits") from None
    except RecursionError:  # nesting that the depth scan did not see
        raise InputError(label, "", "invalid TOML: nested too deeply") from None


MAX_FILE_BYTES = 64 * 2**20
"""Largest problem or catalogue file read [bytes]."""
MAX_NESTING = 100
"""Deepest nesting of arrays, inline tables and dotted keys read from a TOML file."""
MAX_TABLE_BYTES = 16 * 2**20
"""Largest spectrum or measured-data CSV read [bytes] (a 100 000-row spectrum is 3 MB)."""
EXCERPT_CHARACTERS = 24
"""Longest excerpt of a line a message quotes from a data file."""

_LONG_INTEGER = re.compile(r"(?<![\w.])[+-]?\d[\d_]{4000,}")
_SCAN = re.compile(r"[\n#\"'\[\]{}.=,]")


def _read_file(label: str, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file, or an InputError naming it (never blocks on a FIFO)."""
    return read_regular_file(label, limit)


def read_regular_file(label: str, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; every file mountopt reads.

    ``stat`` first, so a FIFO, a device (``/dev/zero``) or a directory is refused by name
    without opening it, and a file larger than the cap is refused before it is read (a 1 GB
    spectrum CSV took 9.5 GB of memory).

    Raises
    ------
    InputError
        Naming the file: not found, not a regular file, too large, unreadable.
    """
    try:
        info = os.stat(label)
    except FileNotFoundError:
        if os.path.lexists(label):
            raise InputError(label, "", "file not found (a broken symbolic link)") from None
        raise InputError(label, "", "file not found") from None
    except NotADirectoryError:
        raise InputError(label, "", "file not found (a part of the path is a file)") from None
    except OSError as exc:
        raise InputError(label, "", f"cannot read the file ({exc.strerror})") from None
    except ValueError:
        raise InputError(label, "", "cannot read the file (a NUL character in its name)") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(label, "", "is a directory, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(label, "", "is not a regular file (a device, FIFO or socket)")
    if info.st_size > limit:
        raise InputError(
            label, "", f"file too large ({info.st_size} bytes; at most {limit} are read)"
        )
    try:
        with open(label, "rb") as f:
            raw = f.read(limit + 1)
    except OSError as exc:
        raise InputError(label, "", f"cannot read the file ({exc.strerror})") from None
    if len(raw) > limit:
        raise InputError(label, "", f"file too large (more than {limit} bytes)")
    return raw


def _too_deep(text: str, limit: int) -> int | None:
    """The line where the document nests deeper than `limit`, or None.

    Depth counts arrays and inline tables, and the parts of a dotted key (``a.b.c = 1``,
    ``[a.b.c]``, ``{a.b = 1}``) on top of them: 50 000 dotted levels in a 100 KB file made
    ``tomllib`` build as many nested tables (14 GB, 83 s). Strings (all four TOML kinds)
    and comments are skipped; a malformed string ends the scan (``tomllib`` then reports it).
    """
    stack: list[tuple[str, int]] = []  # "[" or "{" of each open level, and its key's dots
    base = 0  # dots of the keys of the open levels
    in_key = True  # at a position where a key is written (its dots count)
    header = False  # inside a [table] or [[array of tables]] header
    dots = 0
    line = 1
    i = 0
    n = len(text)
    while True:
        m = _SCAN.search(text, i)
        if m is None:
            return None
        i = m.start()
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
            if not stack:
                in_key, header, dots = True, False, 0
        elif c == "#":
            i = text.find("\n", i)
            if i < 0:
                return None
        elif c == ".":
            if in_key:
                dots += 1
                if len(stack) + base + dots > limit:
                    return line
            i += 1
        elif c == "=":
            in_key = False
            i += 1
        elif c == ",":
            in_key = bool(stack) and stack[-1][0] == "{"
            dots = 0 if in_key else dots
            i += 1
        elif c in "[{":
            if c == "[" and not stack and in_key and not header:
                header = True  # a table header: its dotted name counts, no nesting
                i += 1
                continue
            stack.append((c, dots))
            base += dots
            dots = 0
            if len(stack) + base > limit:
                return line
            in_key = c == "{"
            i += 1
        elif c in "]}":
            if stack:
                base -= stack.pop()[1]
            in_key = False
            i += 1
        elif text.startswith(c * 3, i):  # multi-line string
            end = i + 3
            while True:
                end = text.find(c * 3, end)
                if end < 0:
                    return None
                if c == "'" or not _escaped(text, end):
                    break
                end += 1
            while end + 3 < n and text[end + 3] == c:  # up to two quotes end the content
                end += 1
            line += text.count("\n", i, end)
            i = end + 3
        else:  # one-line string
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if c == '"' and text[j] == "\\" else 1
            if j >= n or text[j] == "\n":
                return None
            i = j + 1


def _escaped(text: str, at: int) -> bool:
    """Whether the character at `at` follows an odd number of backslashes."""
    k = at
    while k > 0 and text[k - 1] == "\\":
        k -= 1
    return (at - k) % 2 == 1


def read_spectrum_csv(path: PathLike) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read a two-column spectrum: frequency [Hz], amplitude (SI of its quantity).

    Lines starting with ``#`` and one header line of non-numbers are skipped; commas,
    semicolons or whitespace separate the columns.

    Raises
    ------
    InputError
        Naming the file and the line for anything else.
    """
    label = str(path)
    raw = read_regular_file(label, MAX_TABLE_BYTES)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(label, "", "cannot read the spectrum file: not UTF-8 text") from None
    freq: list[float] = []
    amp: list[float] = []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        parts = stripped.replace(";", ",").replace(",", " ").split()
        try:
            values = [float(p) for p in parts]
        except ValueError:
            if not freq:
                continue  # a header line
            raise InputError(
                label, f"line {number}", f"expected two numbers{_excerpt(line, freq)}"
            ) from None
        if len(values) != 2 or not all(map(math.isfinite, values)):
            raise InputError(
                label, f"line {number}", f"expected two finite numbers{_excerpt(line, freq)}"
            )
        if values[1] < 0 or values[0] < 0 or (freq and values[0] <= freq[-1]):
            raise InputError(
                label, f"line {number}", "frequencies must increase strictly and values be ≥ 0"
            )
        freq.append(values[0])
        amp.append(values[1])
    if len(freq) < 2:
        raise InputError(label, "", "a spectrum needs at least two rows (frequency, amplitude)")
    return tuple(freq), tuple(amp)


def _excerpt(line: str, rows: list[float]) -> str:
    """A bounded, printable quote of a bad line, only once the file reads as a spectrum.

    ``spectrum_file`` may name any path; a file that is not a spectrum (no two rows of
    numbers before the bad line) is never quoted, only its line is named, so a line of an
    arbitrary file does not reach a message.
    """
    if len(rows) < 2:
        return " (this file does not read as a spectrum: two columns of numbers)"
    text = line.strip()
    cut = text[:EXCERPT_CHARACTERS] + ("…" if len(text) > EXCERPT_CHARACTERS else "")
    return f", got {show(cut)}"


def load_catalogs(paths: Iterable[PathLike]) -> Catalog:
    """Load one or several catalogue files into one :class:`Catalog`.

    A parallel type may refer to a type of any of the files.

    Parameters
    ----------
    paths : iterable of str or os.PathLike
        Catalogue files, or names of shipped catalogues (``"es"``).

    Returns
    -------
    Catalog
        The types of all files.

    Raises
    ------
    InputError
        Naming the catalogue file at fault.
    """
    if isinstance(paths, str | os.PathLike):
        paths = [paths]
    files = [_shipped_or_path(p) for p in paths]
    return Catalog.from_data((str(p), read_toml(p)) for p in files)


def load_catalog(path: PathLike) -> Catalog:
    """Load one catalogue: a file, or a shipped catalogue by name (``"es"``).

    Parameters
    ----------
    path : str or os.PathLike
        A catalogue file (TOML, DESIGN §4), or the name of a shipped catalogue (see
        :func:`mountopt.model.shipped.shipped_catalogs`).

    Returns
    -------
    Catalog
        Its types; pass it in a problem's ``catalogs`` list (``Problem.from_dict``).

    Raises
    ------
    InputError
        Naming the catalogue file and the field at fault.
    """
    return load_catalogs([path])


def _shipped_or_path(entry: PathLike) -> PathLike:
    """The shipped catalogue file for a name such as ``"es"``, else `entry` itself."""
    name = os.fspath(entry)
    if isinstance(name, str) and is_catalog_name(name):
        return shipped_catalogs()[name]
    return entry


def load_problem(path: PathLike) -> Problem:
    """Load a problem file and the catalogues it names.

    Parameters
    ----------
    path : str or os.PathLike
        The problem file (TOML, DESIGN §3).

    Returns
    -------
    Problem
        The validated problem, with ``problem.path`` and ``problem.catalog`` set.

    Raises
    ------
    InputError
        Naming the file (the problem file, or the catalogue file for an error inside a
        catalogue), the field and the problem.
    """
    data = read_toml(path)
    return _load(data, Path(path).parent, str(path), Path(path), None)


def load_problem_dict(
    data: Mapping[str, Any],
    base_dir: PathLike = ".",
    file_label: str = "<problem>",
    *,
    catalog: Catalog | None = None,
) -> Problem:
    """Build a problem from data already parsed (e.g. a dict written in Python).

    Parameters
    ----------
    data : mapping
        The problem, with the keys of a problem file.
    base_dir : str or os.PathLike
        The folder the ``catalogs`` paths are relative to.
    file_label : str
        How errors name the data.
    catalog : Catalog, optional
        Further mount types, used together with those of ``catalogs``.

    Returns
    -------
    Problem
        The validated problem, ``problem.path`` None.

    Raises
    ------
    InputError
        As :func:`load_problem`.
    """
    return _load(data, Path(base_dir), file_label, None, catalog)


def load_problem_from_data(
    data: Mapping[str, Any], base_dir: Path, label: str, path: Path | None
) -> Problem:
    """Validate problem data and bind its catalogues (see :func:`load_problem_dict`)."""
    return _load(data, base_dir, label, path, None)


def _path(path: str, limit: int = 160) -> str:
    """A path for a message: printable, and cut in the middle if longer than `limit`."""
    path = printable(path)
    if len(path) <= limit:
        return path
    return f"{path[: limit // 2]}...{path[-(limit // 2 - 3) :]}"


def _check_referenced(
    label: str, field: str, what: str, rel: str, file: str, problem_file: str | None
) -> None:
    """Check that a file named in the problem is a regular file (and not the problem itself).

    Raises
    ------
    InputError
        Naming the problem file and `field`: a path with control characters, a missing file
        (or a broken symbolic link, or a link loop), a directory, a device or FIFO, the
        problem file itself.
    """
    if not rel.isprintable():
        raise InputError(label, field, f"{what} path {show(rel)} has a control character")
    shown = f"{_path(rel)!r} ({_path(file)})" if rel != file else repr(_path(rel))
    try:
        info = os.stat(file)
    except (FileNotFoundError, NotADirectoryError):
        broken = " (a broken symbolic link)" if os.path.lexists(file) else ""
        raise InputError(label, field, f"{what} file not found: {shown}{broken}") from None
    except OSError as exc:
        raise InputError(label, field, f"cannot read {what} {shown}: {exc.strerror}") from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError(label, field, f"{what} {shown} is a directory")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(label, field, f"{what} {shown} is not a regular file (a device or FIFO)")
    if problem_file is not None and os.path.samefile(file, problem_file):
        raise InputError(label, field, f"{what} {shown} is this problem file itself")


def _load(
    data: Mapping[str, Any],
    base_dir: Path,
    label: str,
    path: Path | None,
    extra: Catalog | None,
) -> Problem:
    data, objects, where = _catalog_objects(data)
    try:
        problem = Problem.model_validate(data, context=LOADER_CONTEXT)
    except ValidationError as exc:
        raise from_validation_error(exc, label, Problem) from None
    return bind_sources(problem, base_dir, label, path, objects, where, extra)


def bind_sources(
    problem: Problem,
    base_dir: Path,
    label: str,
    path: Path | None,
    objects: list[tuple[int, Catalog]] | None = None,
    where: list[int] | None = None,
    extra: Catalog | None = None,
) -> Problem:
    """Load the catalogues and spectrum files a validated problem names, and bind them.

    Parameters
    ----------
    problem : Problem
        Validated, not yet bound.
    base_dir : pathlib.Path
        The folder relative paths are read from.
    label : str
        How errors name the problem.
    path : pathlib.Path or None
        The problem file.
    objects : list of (int, Catalog), optional
        Catalogue objects and their positions in the ``catalogs`` list as given.
    where : list of int, optional
        Position in the list as given of each entry of ``problem.catalogs``.
    extra : Catalog, optional
        Further types (``load_problem_dict(catalog=...)``).

    Returns
    -------
    Problem
        `problem`, bound.

    Raises
    ------
    InputError
        Naming `label` and the ``catalogs`` entry (or the file) at fault.
    """
    check_connected(problem, label)
    objects = objects or []
    problem_file = None if path is None else str(path)
    files: list[str] = []
    sources: dict[int, str | Catalog] = dict(objects)
    for i, rel in enumerate(problem.catalogs):
        at = where[i] if where else i
        field = f"catalogs[{at}]"
        if is_catalog_name(rel):
            file = str(shipped_catalogs()[rel])
            sources[at] = rel
        else:
            file = os.path.normpath(base_dir / rel)
            _check_referenced(label, field, "catalogue", rel, file, problem_file)
            sources[at] = os.path.abspath(file)
        if file in files:
            raise InputError(label, field, f"catalogue {_path(rel)!r} is listed twice")
        files.append(file)
    for i, floor in enumerate(problem.floor_excitations):
        if floor.spectrum_file is not None:
            file = os.path.normpath(base_dir / floor.spectrum_file)
            field = f"floor_excitations[{i}].spectrum_file"
            _check_referenced(label, field, "spectrum file", floor.spectrum_file, file, None)
            freq, amp = read_spectrum_csv(file)
            problem._floor_spectra[floor.name] = (freq, amp, floor.quantity)
    catalog = load_catalogs(files)
    given = [obj for _, obj in objects] + ([] if extra is None else [extra])
    if given:
        try:
            catalog = Catalog([*catalog, *(t for obj in given for t in obj)])
        except ValueError as exc:
            raise InputError(label, "catalogs", str(exc)) from None
    if extra is not None:  # kept as a catalogue object, so that an edited copy still has it
        sources[max(sources, default=-1) + 1] = extra
    problem._catalog_sources = tuple(sources[i] for i in sorted(sources))
    problem._base_dir = Path(os.path.abspath(base_dir))
    return bind_catalog(problem, catalog, file=label, path=path)


def _catalog_objects(
    data: Mapping[str, Any],
) -> tuple[dict[str, Any], list[tuple[int, Catalog]], list[int]]:
    """Split the catalogue objects of ``data["catalogs"]`` from its paths and names.

    Returns the data with paths and names only, the objects with their positions, and the
    position in the original list of each remaining entry (for error messages).
    """
    data = dict(data)
    entries = data.get("catalogs")
    if not isinstance(entries, list | tuple):
        return data, [], []
    objects = [(i, e) for i, e in enumerate(entries) if isinstance(e, Catalog)]
    where = [i for i, e in enumerate(entries) if not isinstance(e, Catalog)]
    if objects:
        data["catalogs"] = [entries[i] for i in where]
    return data, objects, where
