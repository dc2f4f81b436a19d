"""Numbers with units at the file boundary; plain SI floats after it.

A numeric field of a problem or catalogue file may be a TOML number, taken as SI, or a string
with a unit, such as ``"1.5 kN/mm"``, ``"2.73 t"`` or ``"600 rpm"``, which is converted to SI.
This is the only module of mountopt that imports pint, and it does so only when a string has to
be converted.

The annotated types below (``Length``, ``Stiffness``, ...) validate to ``float`` in SI units.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from functools import lru_cache
from typing import Annotated, Any

from pydantic import BeforeValidator

from mountopt.model.errors import show

__all__ = [
    "Angle",
    "Damping",
    "Density",
    "Dimensionless",
    "Force",
    "Frequency",
    "Inertia",
    "Length",
    "Mass",
    "RotationalDamping",
    "RotationalStiffness",
    "Stiffness",
    "quantity",
    "to_si",
    "unit_registry",
]

_NUMBER_AND_UNIT = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*")
_UNIT_NUMBER = re.compile(r"(?<![\w.])((?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)(?![\w.])")

MAX_QUANTITY_CHARS = 100
"""Longest string read as a number with a unit [characters]."""
MAX_UNIT_EXPONENT = 12.0
"""Largest number allowed in a unit expression, as an exponent (``m^3``) [-]."""

# Units of plane angle as pint names them (after removing a prefix such as "milli").
_ANGLE_UNITS = frozenset(
    {
        "radian",
        "degree",
        "arcminute",
        "arcsecond",
        "turn",
        "revolution",
        "cycle",
        "revolutions_per_minute",
        "revolutions_per_second",
        "gon",
        "grade",
    }
)

_KIND_OF_UNIT = {
    "m": "length",
    "kg": "mass",
    "kg/m^3": "density",
    "kg*m^2": "moment of inertia",
    "N/m": "stiffness",
    "N*s/m": "damping coefficient",
    "N": "force",
    "Hz": "frequency",
    "N*m/rad": "rotational stiffness",
    "N*m*s/rad": "rotational damping coefficient",
    "s": "time",
}


@lru_cache(maxsize=1)
def unit_registry() -> Any:
    """Return the one pint ``UnitRegistry`` of mountopt, created on first use.

    Returns
    -------
    pint.UnitRegistry
        The shared registry.
    """
    import pint

    return pint.UnitRegistry()


def to_si(value: Any, unit: str, kind: str | None = None) -> float:
    """Convert a number or a string with a unit to a float in SI units.

    Parameters
    ----------
    value : Any
        A TOML number (taken to be in `unit` already) or a string such as ``"1.5 kN/mm"``.
    unit : str
        The SI unit of the field, in pint syntax (``"N/m"``, ``"Hz"``, ``""`` for none).
    kind : str, optional
        The quantity's name for messages (``"stiffness"``); derived from `unit` if omitted.

    Returns
    -------
    float
        The value in `unit`; always finite.

    Raises
    ------
    ValueError
        If the value is not a number, is NaN or infinite, cannot be parsed, or has the wrong
        dimension. The message says which unit was expected.

    Notes
    -----
    For frequencies (``unit="Hz"``) an angle per time is read as revolutions per time, so
    ``"600 rpm"`` is 10 Hz and ``"62.83 rad/s"`` is 10 Hz (pint alone would give 62.8 Hz for
    both, because it treats the radian as 1).
    """
    kind = kind or _KIND_OF_UNIT.get(unit, "number")
    expected = f"{kind} [{unit}]" if unit else kind
    if isinstance(value, bool):
        raise ValueError(f"expected a {expected}, got a boolean")
    if isinstance(value, int | float):
        try:
            number = float(value)
        except OverflowError:
            number = math.inf
    elif isinstance(value, str):
        number = _parse(value, unit, expected)
    else:
        raise ValueError(
            f"expected a {expected}: a number or a string with a unit, got {_what(value)}"
        )
    if not math.isfinite(number):
        raise ValueError(f"must be a finite number (got {show(value)})")
    return number


def quantity(unit: str, kind: str | None = None) -> Callable[[Any], float]:
    """Return a pydantic before-validator converting a field's value to SI.

    Parameters
    ----------
    unit : str
        The SI unit of the field, in pint syntax.
    kind : str, optional
        The quantity's name for messages.

    Returns
    -------
    callable
        ``value -> float``, for use as ``BeforeValidator(quantity("m"))``.
    """

    def validate(value: Any) -> float:
        return to_si(value, unit, kind)

    return validate


def _what(value: Any) -> str:
    if isinstance(value, list | tuple):
        return "an array"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def _parse(text: str, unit: str, expected: str) -> float:
    if len(text) > MAX_QUANTITY_CHARS:
        raise ValueError(
            f"cannot read {show(text)} ({len(text)} characters) as a {expected}: a number with "
            f"a unit has at most {MAX_QUANTITY_CHARS} characters"
        )
    if "," in text:
        raise ValueError(
            f"cannot read {show(text)}: write the decimal separator as '.', and give one number"
        )
    match = _NUMBER_AND_UNIT.fullmatch(text)
    if match is None:
        raise ValueError(
            f"cannot read {show(text)} as a {expected}: expected a number followed "
            f"by a unit, such as '1.5 kN/mm'"
        )
    number, unit_text = float(match.group(1)), match.group(2)
    _check_unit_numbers(text, unit_text)
    try:
        return _convert(number, unit_text, text, unit, expected)
    except (ArithmeticError, RecursionError):  # pint overflowing on an absurd unit
        raise ValueError(f"cannot convert {show(text)} to {unit or 'a plain number'}") from None


def _check_unit_numbers(text: str, unit_text: str) -> None:
    """Refuse numbers in a unit that pint would turn into huge powers (``m**(10**10**10)``).

    A number may stand in a unit only as a small exponent (``m^2``, ``s**-1``, ``m**0.5``)
    or as a factor (``1/s``); a number raised to a power, or an exponent above
    :data:`MAX_UNIT_EXPONENT`, is refused before pint evaluates it.
    """
    for match in _UNIT_NUMBER.finditer(unit_text):
        value = float(match.group(1))
        after = unit_text[match.end() :].lstrip(" )")
        if abs(value) > MAX_UNIT_EXPONENT or after.startswith(("^", "**")):
            raise ValueError(
                f"unknown unit {show(unit_text)} in {show(text)}: a number in a unit may only "
                f"be a small exponent (at most {MAX_UNIT_EXPONENT:g}) such as 'm^2'"
            )


# Units engineers write, by their exact spelling, with what pint should read. A unit name
# that pint does not know, or that is a case variant of exactly one of these ("KN", "RPM",
# "Kg", "MM"), is read as that one; "Nm" and "kNm" are newton metres (pint alone reads "Nm"
# as number·metre, and a torque of "2 kNm" failed as [length]/[mass]).
_ENGINEERING_UNITS: dict[str, str] = {
    "m": "m",
    "mm": "mm",
    "cm": "cm",
    "km": "km",
    "um": "um",
    "µm": "um",
    "μm": "um",
    "nm": "nm",
    "in": "inch",
    "inch": "inch",
    "ft": "ft",
    "kg": "kg",
    "g": "g",
    "t": "t",
    "tonne": "tonne",
    "tonnes": "tonne",
    "lb": "lb",
    "N": "N",
    "kN": "kN",
    "MN": "MN",
    "mN": "mN",
    "lbf": "lbf",
    "Nm": "(N*m)",
    "kNm": "(kN*m)",
    "MNm": "(MN*m)",
    "Nmm": "(N*mm)",
    "s": "s",
    "ms": "ms",
    "min": "min",
    "h": "h",
    "Hz": "Hz",
    "kHz": "kHz",
    "rpm": "rpm",
    "rps": "rps",
    "rad": "rad",
    "mrad": "mrad",
    "deg": "deg",
    "degree": "degree",
    "degrees": "degree",
    "Pa": "Pa",
    "kPa": "kPa",
    "MPa": "MPa",
    "GPa": "GPa",
}
# Spelled-out names, offered as suggestions for a misspelt unit ("newtn").
_LONG_NAMES = (
    "newton",
    "kilonewton",
    "metre",
    "meter",
    "millimetre",
    "millimeter",
    "kilogram",
    "gram",
    "second",
    "hertz",
    "radian",
    "degree",
    "minute",
    "hour",
    "pascal",
    "inch",
)
_FOLDED: dict[str, list[str]] = {}
for _name in _ENGINEERING_UNITS:
    _FOLDED.setdefault(_name.casefold(), []).append(_name)
_UNIT_NAME = re.compile(r"[^\W\d]+")
_SHORT_TON = ("ton", "tons")


def _normalise_units(unit_text: str, text: str) -> str:
    """The unit text as pint should read it: engineering spellings and case variants resolved.

    Raises
    ------
    ValueError
        For ``ton``/``tons`` (pint's US short ton: ambiguous) and for a case variant that
        could be more than one unit (``"MN"`` or ``"mN"`` for ``"mn"``).
    """

    def replace(match: re.Match) -> str:
        name = match.group(0)
        if name.casefold() in _SHORT_TON:
            raise ValueError(
                f"{show(text)}: '{name}' is ambiguous (pint reads it as the US short ton, "
                f"907.2 kg); write 't' or 'tonne' for 1000 kg"
            )
        if name in _ENGINEERING_UNITS:
            return _ENGINEERING_UNITS[name]
        spellings = _FOLDED.get(name.casefold(), [])
        if len(spellings) > 1:
            listed = " or ".join(repr(v) for v in spellings)
            raise ValueError(f"unit {show(name)} in {show(text)} is ambiguous: write {listed}")
        if len(spellings) == 1 and not _pint_knows(name):
            return _ENGINEERING_UNITS[spellings[0]]
        if len(spellings) == 1 and name.isupper():  # "MM": megamolar to pint, mm meant
            return _ENGINEERING_UNITS[spellings[0]]
        if len(spellings) == 1 and spellings[0] == "kN":  # "kn" is a knot to pint
            return "kN"
        return name

    return _UNIT_NAME.sub(replace, unit_text)


def _pint_knows(name: str) -> bool:
    try:
        unit_registry().parse_units(name)
    except Exception:
        return False
    return True


def _did_you_mean(unit_text: str) -> str:
    """`` (did you mean 'kg'?)`` for the first unknown name in a unit, or ``""``."""
    import difflib

    for name in _UNIT_NAME.findall(unit_text):
        if name in _ENGINEERING_UNITS or _pint_knows(name):
            continue
        known = list(_ENGINEERING_UNITS) + list(_LONG_NAMES)
        close = difflib.get_close_matches(name, known, n=2, cutoff=0.5)
        if not close:
            folded = [n for n in _ENGINEERING_UNITS if n.casefold().startswith(name.casefold())]
            close = folded[:2]
        if close:
            return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"
    return ""


def _convert(number: float, unit_text: str, text: str, unit: str, expected: str) -> float:
    ureg = unit_registry()
    pint_text = _normalise_units(unit_text, text)
    try:
        units = ureg.parse_units(pint_text)
    except Exception:
        raise ValueError(
            f"unknown unit {show(unit_text)} in {show(text)}{_did_you_mean(unit_text)}"
        ) from None
    quantity_ = ureg.Quantity(number, units)
    target = ureg.parse_units(unit)
    if unit and not unit_text and quantity_.dimensionless and not target.dimensionless:
        raise ValueError(
            f"{show(text)} has no unit: write it as a TOML number to mean {unit}, or add a unit"
        )
    if quantity_.dimensionality != target.dimensionality:
        raise ValueError(f"expected a {expected}; {show(text)} is {_dimension_name(quantity_)}")
    if unit == "Hz" and _angle_exponent(quantity_) == 1:
        return float(quantity_.to("turn/s").magnitude)
    if unit == "Hz" and _angle_exponent(quantity_) != 0:
        raise ValueError(f"cannot read {show(text)} as a frequency")
    try:
        return float(quantity_.to(target).magnitude)
    except Exception:
        raise ValueError(f"cannot convert {show(text)} to {unit}") from None


def _angle_exponent(q: Any) -> int:
    """Net power of plane-angle units in a quantity's unit (``rpm`` -> 1, ``Hz`` -> 0)."""
    ureg = unit_registry()
    total = 0
    for name, power in q.unit_items():
        for _prefix, base, _suffix in ureg.parse_unit_name(name):
            if base in _ANGLE_UNITS:
                total += power
            break
    return int(total)


def _dimension_name(q: Any) -> str:
    ureg = unit_registry()
    for unit, kind in _KIND_OF_UNIT.items():
        if ureg.parse_units(unit).dimensionality == q.dimensionality:
            return f"a {kind} [{unit}]"
    if q.dimensionless:
        return "a plain number"
    return f"of dimension {q.dimensionality}"


Length = Annotated[float, BeforeValidator(quantity("m"))]
"""Length or position [m]."""
Mass = Annotated[float, BeforeValidator(quantity("kg"))]
"""Mass [kg]."""
Density = Annotated[float, BeforeValidator(quantity("kg/m^3"))]
"""Density [kg/m^3]."""
Inertia = Annotated[float, BeforeValidator(quantity("kg*m^2"))]
"""Moment or product of inertia [kg m^2]."""
Stiffness = Annotated[float, BeforeValidator(quantity("N/m"))]
"""Translational stiffness [N/m]."""
Damping = Annotated[float, BeforeValidator(quantity("N*s/m"))]
"""Translational viscous damping coefficient [N s/m]."""
Force = Annotated[float, BeforeValidator(quantity("N"))]
"""Force [N]."""
Frequency = Annotated[float, BeforeValidator(quantity("Hz"))]
"""Frequency [Hz]; ``"600 rpm"`` reads as 10 Hz."""
RotationalStiffness = Annotated[float, BeforeValidator(quantity("N*m/rad"))]
"""Rotational stiffness [N m/rad]."""
RotationalDamping = Annotated[float, BeforeValidator(quantity("N*m*s/rad"))]
"""Rotational viscous damping coefficient [N m s/rad]."""
Velocity = Annotated[float, BeforeValidator(quantity("m/s"))]
"""Velocity [m/s]."""
Acceleration = Annotated[float, BeforeValidator(quantity("m/s^2"))]
"""Acceleration [m/s²]."""
Angle = Annotated[float, BeforeValidator(quantity("rad", "angle"))]
"""Plane angle [rad]."""
Dimensionless = Annotated[float, BeforeValidator(quantity(""))]
"""A plain number [-]."""
