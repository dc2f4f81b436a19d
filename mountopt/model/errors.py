"""Errors raised while reading problem and catalogue files.

Every problem with an input file is reported as one :class:`InputError` that names the file,
the field (as a dotted path with list indices, in the file's own key names, for example
``mounts[2].stiffness[1]``) and what is wrong. Pydantic's ``ValidationError`` never escapes
the loader: :func:`from_validation_error` translates it.
"""

from __future__ import annotations

import difflib
import math
import re
import reprlib
import types
import typing
from collections.abc import Iterable, Sequence
from typing import Any

from pydantic import BaseModel, ValidationError

Loc = tuple[str | int, ...]

SHOWN_CHARS = 60
"""Most characters of a value from a file that a message repeats."""
SHOWN_NAMES = 10
"""Most known names a message lists."""

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_REPR = reprlib.Repr()
_REPR.maxstring = SHOWN_CHARS
_REPR.maxother = SHOWN_CHARS
_REPR.maxlevel = 3
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 4


def printable(text: str) -> str:
    """Escape the characters of `text` that are not printable (newlines, NUL, escapes).

    Parameters
    ----------
    text : str
        Any text.

    Returns
    -------
    str
        `text` with every non-printable character written as ``\\n``, ``\\xNN``, ``\\uNNNN``
        or ``\\UNNNNNNNN``; unchanged if it is printable already.
    """
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in text)


def show(value: Any) -> str:
    """Write a value read from a file for a message: short, one line, never failing.

    Long strings and arrays are cut (``'xxxx...'``), deep nesting is elided, an integer too
    long to print is described by its number of digits.

    Parameters
    ----------
    value : Any
        A value from a parsed file.

    Returns
    -------
    str
        Its representation, at most a few dozen characters.
    """
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, int):
        if abs(value) < 10**30:
            return repr(value)
        digits = int(value.bit_length() * math.log10(2)) + 1
        return f"{'-' if value < 0 else ''}an integer of about {digits} digits"
    if isinstance(value, float) and math.isfinite(value):
        return f"{value:g}"
    try:
        text = _REPR.repr(value)
    except Exception:
        text = f"<{type(value).__name__}>"
    return printable(text)


class InputError(Exception):
    """A problem or catalogue file that cannot be used.

    Parameters
    ----------
    file : str
        The file, as given by the user or resolved from a reference to it.
    field : str
        Where in the file: a dotted field path with list indices (``bodies[0].inertia``),
        ``line N`` for a TOML syntax error, or ``""`` when the whole file is at fault
        (not found, not readable, not UTF-8).
    message : str
        What is wrong, in words a user of the file understands.
    """

    def __init__(self, file: str, field: str, message: str) -> None:
        file, field, message = printable(str(file)), printable(field), printable(message)
        super().__init__(file, field, message)
        self.file = file
        self.field = field
        self.message = message

    def __str__(self) -> str:
        if self.field:
            return f"{self.file}: {self.field}: {self.message}"
        return f"{self.file}: {self.message}"


class UnknownTypeError(KeyError):
    """A mount type name that no loaded catalogue defines.

    Parameters
    ----------
    name : str
        The name asked for.
    known : sequence of str
        The names the catalogues define.
    """

    def __init__(self, name: str, known: Sequence[str]) -> None:
        super().__init__(name)
        self.name = name
        self.known = tuple(known)
        self.close_matches = tuple(difflib.get_close_matches(name, self.known, n=3))
        self.message = unknown_name_message("mount type", name, self.known)

    def __str__(self) -> str:
        return self.message


class FieldValueError(ValueError):
    """A ``ValueError`` that points below the field being validated.

    Raised from pydantic validators; :func:`from_validation_error` appends ``loc`` to the
    location pydantic reports, so that a model-level check can name the field it is about
    (``mounts[2].body`` rather than ``mounts[2]``).

    Parameters
    ----------
    message : str
        What is wrong.
    loc : tuple of str or int
        Path below the validated object, e.g. ``("mounts", 2, "body")``.
    """

    def __init__(self, message: str, loc: Loc = ()) -> None:
        super().__init__(message)
        self.loc = tuple(loc)


def unknown_name_message(kind: str, name: str, known: Iterable[str]) -> str:
    """Describe an unknown name, suggesting close matches or listing the known names.

    Parameters
    ----------
    kind : str
        What the name should denote, e.g. ``"body"`` or ``"mount type"``.
    name : str
        The unknown name.
    known : iterable of str
        The valid names.

    Returns
    -------
    str
        For example ``unknown mount type 'ES 3x5'; did you mean 'ES 3x50'?``.
    """
    known = list(known)
    text = f"unknown {kind} {show(name)}"
    close = difflib.get_close_matches(name, known, n=3) if len(name) <= SHOWN_CHARS else []
    if close:
        return f"{text}; did you mean {_or_list(close)}?"
    if known:
        listed = ", ".join(show(k) for k in known[:SHOWN_NAMES])
        if len(known) > SHOWN_NAMES:
            listed += f" and {len(known) - SHOWN_NAMES} more"
        return f"{text}; known: {listed}"
    return f"{text}; none are defined"


def _or_list(names: Sequence[str]) -> str:
    quoted = [show(n) for n in names]
    if len(quoted) == 1:
        return quoted[0]
    return ", ".join(quoted[:-1]) + " or " + quoted[-1]


def format_loc(loc: Loc) -> str:
    """Write a location tuple as a field path.

    Parameters
    ----------
    loc : tuple of str or int
        For example ``("mounts", 2, "stiffness", 1)``.

    Returns
    -------
    str
        For example ``mounts[2].stiffness[1]``. A key that is not a bare TOML key (empty, or
        with spaces, dots, brackets, quotes or control characters) is quoted as in TOML, with
        non-printable characters escaped: ``bodies[0]."odd key"``.
    """
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            part = str(part)
            if not _BARE_KEY.fullmatch(part):
                escaped = part.replace("\\", "\\\\").replace('"', '\\"')
                part = '"' + "".join(_toml_escape(ch) for ch in escaped) + '"'
            out += f".{part}" if out else part
    return out


def _toml_escape(ch: str) -> str:
    if ch.isprintable():
        return ch
    code = ord(ch)
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


def from_validation_error(
    exc: ValidationError, file: str, model: type[BaseModel] | None = None
) -> InputError:
    """Translate pydantic's ``ValidationError`` into an :class:`InputError`.

    The first error is reported; if there are more, `` (and N more problems)`` is appended.

    Parameters
    ----------
    exc : pydantic.ValidationError
        The error raised by validating a file's data.
    file : str
        The file the data came from.
    model : type of pydantic.BaseModel, optional
        The root schema, used to list the allowed keys when a key is unknown.

    Returns
    -------
    InputError
        The translated error.
    """
    errors = _most_helpful_first(exc.errors())
    first = errors[0]
    loc: Loc = tuple(first["loc"])
    error = first.get("ctx", {}).get("error")
    if isinstance(error, FieldValueError):
        loc = loc + error.loc
    message = _message(first, loc, model)
    # every key missing from the same table is listed, not counted ("name, bodies, mounts")
    siblings = [e for e in errors if e["type"] == "missing" and tuple(e["loc"])[:-1] == loc[:-1]]
    if first["type"] == "missing" and len(siblings) > 1:
        names = ", ".join(str(tuple(e["loc"])[-1]) for e in siblings)
        message = f"required keys are missing: {names}"
        if not loc[:-1] and len(siblings) == len(errors) and exc.errors()[0].get("input") == {}:
            message = f"the file is empty: {message}"
    more = len(errors) - (len(siblings) if first["type"] == "missing" else 1)
    if more > 0:
        message += f" (and {more} more problem{'s' if more > 1 else ''})"
    return InputError(file, format_loc(loc), message)


def _most_helpful_first(errors: list[Any]) -> list[Any]:
    """Drop pydantic's follow-on errors and put a misspelt key before the missing one.

    - A list with a minimum length whose item failed is also reported as too short: dropped.
    - A key written ``centre`` for ``center`` gives a "missing" and an "unknown key" error in
      the same table: the unknown key (with its suggestion) takes the missing one's place and
      the missing one is dropped.
    """
    locs = [tuple(err["loc"]) for err in errors]
    dropped: set[int] = set()
    replaced: dict[int, int] = {}
    for i, (err, loc) in enumerate(zip(errors, locs, strict=True)):
        if err["type"] == "too_short" and any(
            len(other) > len(loc) and other[: len(loc)] == loc for other in locs
        ):
            dropped.add(i)
        elif err["type"] == "missing":
            for j, other in enumerate(locs):
                if (
                    j not in dropped
                    and errors[j]["type"] == "extra_forbidden"
                    and other[:-1] == loc[:-1]
                    and difflib.get_close_matches(str(other[-1]), [str(loc[-1])], n=1)
                ):
                    replaced[i] = j
                    dropped.add(j)
                    break
    return [errors[replaced.get(i, i)] for i in range(len(errors)) if i not in dropped]


def _message(err: Any, loc: Loc, model: type[BaseModel] | None) -> str:
    kind = err["type"]
    ctx = err.get("ctx", {})
    value = err.get("input")
    if kind in ("value_error", "assertion_error"):
        return str(ctx.get("error", err["msg"]))
    if kind == "missing":
        return "required key is missing"
    if kind == "extra_forbidden":
        allowed = _allowed_keys(model, loc[:-1])
        if not allowed:
            return "unknown key"
        close = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        return f"unknown key{hint} (allowed: {', '.join(allowed)})"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        words = {
            "greater_than": "greater than",
            "greater_than_equal": "at least",
            "less_than": "less than",
            "less_than_equal": "at most",
        }[kind]
        bound = next(iter(v for k, v in ctx.items() if k in ("gt", "ge", "lt", "le")))
        return f"must be {words} {_show(bound)} (got {_show(value)})"
    if kind == "too_short":
        n = ctx.get("min_length")
        return f"must have at least {n} entr{'y' if n == 1 else 'ies'}"
    if kind == "too_long":
        n = ctx.get("max_length")
        return f"must have at most {n} entr{'y' if n == 1 else 'ies'}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected')} (got {_show(value)})"
    if kind == "model_type" or kind == "dict_type":
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value) and loc:
            return (
                f"expected a table, got an array of tables: write [{loc[-1]}] (single "
                f"brackets), not [[{loc[-1]}]]"
            )
        return f"expected a table, got {_describe(value)}"
    if kind in ("tuple_type", "list_type"):
        if isinstance(value, dict) and loc and isinstance(loc[-1], str):
            return (
                f"expected an array of tables, got a table: write [[{loc[-1]}]] (double "
                f"brackets) before each entry, not [{loc[-1]}]"
            )
        return f"expected an array, got {_describe(value)}"
    if kind in ("string_type", "str_type"):
        return f"expected a string, got {_describe(value)}"
    if kind.startswith("int_"):
        return f"expected an integer, got {_describe(value)}"
    if kind == "string_too_short":
        return "must not be empty"
    msg = str(err["msg"])
    return msg.replace("Input should be", "must be")


_show = show


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    if isinstance(value, str):
        return f"the string {show(value)}"
    if isinstance(value, int) and abs(value) >= 10**30:
        return show(value)
    if isinstance(value, int | float):
        return f"the number {show(value)}"
    return f"a {type(value).__name__}"


def _allowed_keys(model: type[BaseModel] | None, loc: Loc) -> list[str]:
    """The keys the schema allows at ``loc`` (empty if it cannot tell)."""
    target: Any = model
    for part in loc:
        target = _step(target, part)
        if target is None:
            return []
    target = _unwrap(target)
    if isinstance(target, type) and issubclass(target, BaseModel):
        return [f.alias or name for name, f in target.model_fields.items()]
    return []


def _unwrap(tp: Any) -> Any:
    """Strip ``Annotated`` and ``X | None`` from a type annotation."""
    while True:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if len(args) != 1:
                return tp
            tp = args[0]
        else:
            return tp


def _step(tp: Any, part: str | int) -> Any:
    tp = _unwrap(tp)
    if isinstance(part, str):
        if isinstance(tp, type) and issubclass(tp, BaseModel) and part in tp.model_fields:
            return tp.model_fields[part].annotation
        return None
    args = typing.get_args(tp)
    if typing.get_origin(tp) in (tuple, list) and args:
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0]
        if typing.get_origin(tp) is list:
            return args[0]
        return args[part] if part < len(args) else None
    return None
