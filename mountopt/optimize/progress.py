"""A ``rich`` progress display for ``solve`` on stderr: designs done of all, evaluated and
cut, the incumbent, designs per second and time remaining."""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

__all__ = ["SolveProgress"]


class SolveProgress:
    """Progress of the type search, fed by ``solve(report=...)``.

    Parameters
    ----------
    console : rich.console.Console, optional
        Where to draw; default stderr.
    """

    def __init__(self, console: Console | None = None) -> None:
        self.console = console or Console(stderr=True)
        self._progress = Progress(
            TextColumn("solve"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[detail]}"),
            TextColumn("{task.fields[rate]}"),
            TimeElapsedColumn(),
            TextColumn("left"),
            TimeRemainingColumn(),
            console=self.console,
            transient=True,
            speed_estimate_period=30.0,
        )
        self._task = self._progress.add_task("solve", total=None, detail="", rate="")

    def __enter__(self) -> SolveProgress:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def __call__(self, state: dict[str, Any]) -> None:
        """Show one state of the search (keys of :func:`search_types`' ``report``)."""
        incumbent = state.get("incumbent")
        detail = f"evaluated {state['evaluated']:,}, cut {state['cut']:,}, incumbent " + (
            "none" if incumbent is None else f"{incumbent:.4g}"
        )
        seconds = max(state.get("seconds", 0.0), 1e-9)
        rate = f"{state['done'] / seconds:,.0f} designs/s"
        self._progress.update(
            self._task, completed=state["done"], total=state["total"], detail=detail, rate=rate
        )
