"""The table of undamped modes, one definition for the terminal, HTML and Markdown reports.

A suspension mode is named by its dominant machine coordinate (kinetic-energy share of the
fitted rigid motion). An internal (joint) mode, whose mounts hold less than
:data:`mountopt.analysis.advice.INTERNAL_BELOW` of its strain energy, is marked ``internal``
instead: its rigid fit can be large in a reduced coordinate set (the 3-DOF lathe's 164 Hz
mode fits a rigid rz turn to 86 %), yet the joints, not the mounts, set its frequency.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..analysis.advice import INTERNAL_BELOW, mount_energy_shares

if TYPE_CHECKING:
    from ..analysis.results import AnalysisResult

__all__ = ["MODE_COLUMNS", "MODE_NUMERIC", "ModeRows", "mode_notes", "mode_rows", "shown_modes"]

#: Column headers of the mode table.
MODE_COLUMNS = (
    "#",
    "f [Hz]",
    "ζ [-]",
    "dominant",
    "energy share",
    "rigid fit",
    "in mounts",
    "λ = 1/ω² [s²]",
)
#: Per column: right-aligned (a number).
MODE_NUMERIC = (True, True, True, False, True, True, True, True)


@dataclass(frozen=True)
class ModeRows:
    """Text cells of the first ``shown`` modes.

    Attributes
    ----------
    rows : list of list of str
        One row per mode, cells as :data:`MODE_COLUMNS`.
    shown : int
        Number of modes listed.
    total : int
        Number of modes.
    internal : int
        How many listed modes are internal.
    hidden_from_hz : float or None
        Frequency of the first mode not listed [Hz], None when all are.
    """

    rows: list[list[str]]
    shown: int
    total: int
    internal: int
    hidden_from_hz: float | None


def _fmt(value: float | None, spec: str) -> str:
    if value is None or not np.isfinite(value):
        return "–"
    return format(value, spec)


def _percent(value: float | None) -> str:
    return "–" if value is None or not np.isfinite(value) else f"{100 * value:.0f} %"


def shown_modes(result: AnalysisResult, limit: int = 12) -> int:
    """Modes to list: all up to the isolation window's upper edge and one more, at least six;
    without a window the first ``limit``."""
    if result.isolation.window_hz is None:
        return min(len(result.modes), limit)
    upper = result.isolation.window_hz[1]
    below = sum(1 for m in result.modes if m.frequency_hz <= upper)
    return min(len(result.modes), max(6, below + 1))


def mode_rows(result: AnalysisResult) -> ModeRows:
    """The mode table's cells; internal modes marked, with their rigid fit and mount share.

    Parameters
    ----------
    result : AnalysisResult
        The analysis.
    """
    shown = shown_modes(result)
    in_mounts = mount_energy_shares(result)
    rows, internal = [], 0
    for r, (mode, held) in enumerate(zip(result.modes[:shown], in_mounts, strict=False), 1):
        is_internal = held is not None and held < INTERNAL_BELOW
        internal += is_internal
        rows.append(
            [
                str(r),
                f"{mode.frequency_hz:.3f}",
                _fmt(mode.damping_ratio, ".4f"),
                "internal" if is_internal else mode.dominant,
                "–" if is_internal else _percent(mode.dominant_share),
                _percent(mode.rigid_fit),
                _percent(held),
                _fmt(mode.eigenvalue_s2, ".4e"),
            ]
        )
    hidden = result.modes[shown].frequency_hz if shown < len(result.modes) else None
    return ModeRows(rows, shown, len(result.modes), internal, hidden)


def mode_notes(table: ModeRows) -> list[str]:
    """What the reader needs to read the table: hidden modes and what ``internal`` means."""
    notes = []
    if table.internal:
        notes.append(
            f"internal: the mounts hold less than {100 * INTERNAL_BELOW:.0f} % of the mode's "
            "strain energy (the joints hold the rest), so it is a mode of the machine's "
            "structure, not of its suspension; rigid fit = kinetic energy of the best-fitting "
            "rigid motion over the mode's; in mounts = mounts' share of the strain energy"
        )
    if table.hidden_from_hz is not None:
        notes.append(
            f"{table.total - table.shown} modes from {table.hidden_from_hz:.0f} Hz up not "
            "listed (all are in --json)"
        )
    return notes
