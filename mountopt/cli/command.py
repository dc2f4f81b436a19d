"""What every command does the same way: fail with one line, load the problem, run the
library's work and map its faults to exit codes (:mod:`mountopt.cli.faults`). No physics.

A command module parses its options, then calls :func:`load_problem_or_exit` and
:func:`run_or_exit` around the library call, and prints with :func:`output_console`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn, TypeVar

import typer

from ..report.terminal import SafeConsole
from .faults import EXIT_BAD_INPUT, EXIT_FAILURE, failure

if TYPE_CHECKING:
    from rich.console import Console

    from ..model import Problem

__all__ = [
    "error_console",
    "fail",
    "layout_warnings",
    "load_problem_or_exit",
    "one_line",
    "output_console",
    "print_warnings",
    "run_or_exit",
]

T = TypeVar("T")


def error_console() -> Console:
    """The stderr console of messages and errors (no markup highlighting, soft wrap)."""
    return SafeConsole(stderr=True, highlight=False, soft_wrap=True)


def output_console() -> Console:
    """The stdout console of tables (at least 130 columns wide, so tables do not fold)."""
    return SafeConsole(highlight=False, width=max(130, SafeConsole().width))


def one_line(message: object) -> str:
    """A message as one printable line (an exception's text may hold newlines); an empty
    one is named by its type."""
    from ..model.errors import printable

    lines = [line.strip() for line in str(message).splitlines() if line.strip()]
    return printable(" ".join(lines)) or type(message).__name__


def fail(message: object, code: int) -> NoReturn:
    """``error: message`` as one line on stderr (:func:`one_line`), then exit with ``code``."""
    error_console().print(f"error: {one_line(message)}", markup=False)
    raise typer.Exit(code)


def layout_warnings(problem: Problem, file: object, action: str) -> list[str]:
    """Check the layout before any solve: a model fault exits 2 (as in ``analyze``); the
    model's warnings (plausibility, free motions) as ``analyze`` words them, to print after
    the result (warnings come after an error line or not at all)."""
    from ..analysis.support import model_warnings

    try:
        lines = model_warnings(problem)
    except Exception as err:  # reported without a traceback, one exit code per fault
        fail(*failure(err, file, action))
    return [f"warning: {line}" for line in lines]


def print_warnings(lines: list[str], console: Console) -> None:
    """The warnings, each one printable line, on the given (stderr) console."""
    for line in lines:
        console.print(line, markup=False)


def load_problem_or_exit(file: Path) -> Problem:
    """The problem file, or exit 2 with the loader's message (file and field named)."""
    from ..model import InputError, load_problem

    try:
        return load_problem(file)
    except InputError as err:
        fail(str(err), EXIT_BAD_INPUT)


def run_or_exit(work: Callable[[], T], file: Path, action: str, out: Path | None = None) -> T:
    """``work()``, with every fault out of it reported as one line and its exit code.

    Parameters
    ----------
    work : callable
        The library call, without arguments.
    file : Path
        The problem file, named in the message.
    action : str
        What is done, e.g. ``"report"`` (``FILE: report failed: …``).
    out : Path, optional
        The output written: an ``OSError`` is then ``OUT: cannot write: …`` (exit 1).
    """
    try:
        return work()
    except OSError as err:
        if out is None:
            fail(*failure(err, file, action))
        fail(f"{out}: cannot write: {err.strerror or err}", EXIT_FAILURE)
    except typer.Exit:
        raise
    except Exception as err:  # reported without a traceback, one exit code per fault
        fail(*failure(err, file, action))
