"""Display units of reports and tables (``--units mm``); every computation stays in SI.

The user chooses the length unit in which displacements, deflections and positions are shown;
stiffness is then shown per that length (N/mm for ``mm``) and damping as N s per that length.
Frequencies are always in Hz, forces in N, phases in degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LENGTH_UNITS", "DisplayUnits", "parse_units"]

#: Length units that may be chosen, with their size in metres.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "in": 0.0254}
_ALIASES = {"si": "m", "µm": "um", "μm": "um", "micron": "um", "inch": "in"}
_LABELS = {"m": "m", "cm": "cm", "mm": "mm", "um": "µm", "in": "in"}


@dataclass(frozen=True)
class DisplayUnits:
    """How SI values are shown.

    Attributes
    ----------
    length : str
        Key of :data:`LENGTH_UNITS` (``m``, ``cm``, ``mm``, ``um``, ``in``).
    """

    length: str = "mm"

    @property
    def length_factor(self) -> float:
        """Size of the display length unit [m]."""
        return LENGTH_UNITS[self.length]

    @property
    def length_label(self) -> str:
        """Printable symbol of the length unit (``µm`` for ``um``)."""
        return _LABELS[self.length]

    @property
    def stiffness_label(self) -> str:
        """Printable stiffness unit, N per display length."""
        return f"N/{self.length_label}"

    @property
    def damping_label(self) -> str:
        """Printable damping unit, N s per display length."""
        return f"N s/{self.length_label}"

    def length_value(self, metres: float) -> float:
        """A length [m] in the display unit."""
        return metres / self.length_factor

    def stiffness_value(self, n_per_m: float) -> float:
        """A stiffness [N/m] in N per display length."""
        return n_per_m * self.length_factor

    def damping_value(self, ns_per_m: float) -> float:
        """A damping coefficient [N s/m] in N s per display length."""
        return ns_per_m * self.length_factor


def parse_units(text: str | None) -> DisplayUnits:
    """Parse a ``--units`` value.

    Parameters
    ----------
    text : str or None
        ``m`` (or ``si``), ``cm``, ``mm``, ``um`` (or ``µm``), ``in``; None gives the
        default, mm.

    Returns
    -------
    DisplayUnits
        The display units.

    Raises
    ------
    ValueError
        For any other value (the message lists the allowed ones).
    """
    if text is None:
        return DisplayUnits()
    key = text.strip()
    key = _ALIASES.get(key.lower(), key.lower() if key.lower() in LENGTH_UNITS else key)
    if key not in LENGTH_UNITS:
        allowed = ", ".join(LENGTH_UNITS)
        raise ValueError(f"unknown length unit {text!r} (allowed: {allowed}, or si)")
    return DisplayUnits(key)
