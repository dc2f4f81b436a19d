"""Terminal output that a problem file cannot take over.

Names in a problem (its ``name``, mounts, bodies, excitations) reach the terminal. An escape
sequence in one (``\\x1b[2J`` clears the screen, ``\\x1b]0;…\\x07`` retitles the window)
would be obeyed by the terminal: rich strips only a few control characters, not ESC.
:class:`SafeConsole` escapes every control character of the text it is given (except the
line breaks and tabs of mountopt's own layout) before rich renders it, so its own colours
still work and a name is shown as written, e.g. ``\\x1b[2J``.
"""

from __future__ import annotations

from typing import Any

from rich.console import Console

__all__ = ["SafeConsole", "terminal_text"]


def terminal_text(text: str) -> str:
    """`text` with every control character but newline and tab written as an escape."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() or ch in "\n\t" else repr(ch)[1:-1] for ch in text)


class SafeConsole(Console):
    """A rich Console whose strings (printed, or in table cells) are :func:`terminal_text`."""

    def render_str(self, text: str, *args: Any, **kwargs: Any):
        return super().render_str(terminal_text(text), *args, **kwargs)
