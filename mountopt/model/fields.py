"""Field types shared by the problem and catalogue schemas: names, vectors, tensors, frames."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Annotated, Any

import numpy as np
from pydantic import AfterValidator, BeforeValidator, ConfigDict, Field, StrictInt, StrictStr

from mountopt.model.errors import FieldValueError, format_loc, show
from mountopt.model.units import (
    Damping,
    Dimensionless,
    Inertia,
    Length,
    RotationalDamping,
    RotationalStiffness,
    Stiffness,
)

STRICT = ConfigDict(extra="forbid", frozen=True)
"""Model configuration of every file schema: unknown keys rejected, instances immutable."""

SYMMETRY_RTOL = 1e-9
"""Relative tolerance of the inertia tensor's symmetry and triangle-inequality checks [-]."""
ORTHONORMAL_TOL = 1e-6
"""Absolute tolerance of the orthonormality check of element axes [-]."""


def _nonblank(text: str) -> str:
    if not text.strip():
        raise ValueError("must not be empty")
    return text


Name = Annotated[StrictStr, AfterValidator(_nonblank)]
"""A non-empty name."""
Count = Annotated[StrictInt, Field(ge=1)]
"""A whole number >= 1."""


def array_of(n: int) -> Callable[[Any], Any]:
    """Return a before-validator requiring an array of exactly `n` entries.

    Parameters
    ----------
    n : int
        The required number of entries.

    Returns
    -------
    callable
        Passes a list or tuple of length `n` through; raises ``ValueError`` otherwise.
    """

    def check(value: Any) -> Any:
        if isinstance(value, list | tuple):
            if len(value) != n:
                raise ValueError(f"expected an array of {n} values, got {len(value)}")
            return value
        raise ValueError(f"expected an array of {n} values, got {_what(value)}")

    return check


def _what(value: Any) -> str:
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, str):
        return f"the string {show(value)}"
    if isinstance(value, int | float):
        return "a single number"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def _scalar_to_three(value: Any) -> Any:
    if isinstance(value, list | tuple):
        return value
    return [value, value, value]


NonNegative = Field(ge=0.0)
Positive = Field(gt=0.0)

Point = Annotated[tuple[Length, Length, Length], BeforeValidator(array_of(3))]
"""A position or offset in global coordinates (x, y, z) [m]."""
Size = Annotated[
    tuple[Annotated[Length, Positive], Annotated[Length, Positive], Annotated[Length, Positive]],
    BeforeValidator(array_of(3)),
]
"""Edge lengths of a box (a_x, a_y, a_z), each > 0 [m]."""

_PosK = Annotated[Stiffness, Positive]
_NonNegK = Annotated[Stiffness, NonNegative]
_NonNegB = Annotated[Damping, NonNegative]
_NonNegKr = Annotated[RotationalStiffness, NonNegative]
_NonNegBr = Annotated[RotationalDamping, NonNegative]
_NonNegEta = Annotated[Dimensionless, NonNegative]

PositiveStiffness3 = Annotated[tuple[_PosK, _PosK, _PosK], BeforeValidator(array_of(3))]
"""Stiffness along local x, y, z, each > 0 [N/m]."""
Stiffness3 = Annotated[tuple[_NonNegK, _NonNegK, _NonNegK], BeforeValidator(array_of(3))]
"""Stiffness along local x, y, z, each >= 0 [N/m]."""
Damping3 = Annotated[tuple[_NonNegB, _NonNegB, _NonNegB], BeforeValidator(array_of(3))]
"""Viscous damping along local x, y, z, each >= 0 [N s/m]."""
RotationalStiffness3 = Annotated[
    tuple[_NonNegKr, _NonNegKr, _NonNegKr], BeforeValidator(array_of(3))
]
"""Rotational stiffness about local x, y, z, each >= 0 [N m/rad]."""
RotationalDamping3 = Annotated[tuple[_NonNegBr, _NonNegBr, _NonNegBr], BeforeValidator(array_of(3))]
"""Rotational damping about local x, y, z, each >= 0 [N m s/rad]."""
LossFactor3 = Annotated[
    tuple[_NonNegEta, _NonNegEta, _NonNegEta],
    BeforeValidator(array_of(3)),
    BeforeValidator(_scalar_to_three),
]
"""Loss factor along local x, y, z, each >= 0 [-]; one number means the same on all axes."""


def _nonzero_unit(v: tuple[float, float, float]) -> tuple[float, float, float]:
    norm = math.hypot(*v)
    if norm == 0.0:
        raise ValueError("direction must not be the zero vector")
    return (v[0] / norm, v[1] / norm, v[2] / norm)


Direction = Annotated[
    tuple[Dimensionless, Dimensionless, Dimensionless],
    BeforeValidator(array_of(3)),
    AfterValidator(_nonzero_unit),
]
"""A non-zero direction vector, stored normalised to length 1 [-]."""

_Row = Annotated[tuple[Dimensionless, Dimensionless, Dimensionless], BeforeValidator(array_of(3))]
Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def _orthonormal(rows: Matrix3) -> Matrix3:
    r = np.array(rows, dtype=float)
    with np.errstate(all="ignore"):  # 1e308 entries: the lengths overflow to inf, refused below
        gram = r @ r.T
    for i in range(3):
        if abs(gram[i, i] - 1.0) > ORTHONORMAL_TOL:
            raise ValueError(
                f"rows of axes must be orthonormal: row {i} has length {math.sqrt(gram[i, i]):.6g}"
            )
    for i, j in ((0, 1), (0, 2), (1, 2)):
        if abs(gram[i, j]) > ORTHONORMAL_TOL:
            raise ValueError(
                f"rows of axes must be orthonormal: rows {i} and {j} are not perpendicular "
                f"(dot product {gram[i, j]:.6g})"
            )
    return rows


Axes = Annotated[
    tuple[_Row, _Row, _Row], BeforeValidator(array_of(3)), AfterValidator(_orthonormal)
]
"""Element orientation: rows are the local x, y, z axes in global coordinates [-]."""

_InertiaRow = Annotated[tuple[Inertia, Inertia, Inertia], BeforeValidator(array_of(3))]


def check_inertia(rows: Matrix3) -> Matrix3:
    """Check that a 3x3 inertia tensor is physically possible.

    Parameters
    ----------
    rows : tuple of 3 tuples of 3 floats
        Inertia tensor about the centre of mass [kg m^2].

    Returns
    -------
    tuple of 3 tuples of 3 floats
        `rows`, unchanged.

    Raises
    ------
    ValueError
        If the tensor is not symmetric (relative tolerance ``SYMMETRY_RTOL``), not positive
        definite, or its principal moments violate the triangle inequality I1 + I2 >= I3.
    """
    t = np.array(rows, dtype=float)
    scale = float(np.max(np.abs(t)))
    if scale == 0.0:
        raise ValueError("inertia tensor must not be zero")
    for i, j in ((0, 1), (0, 2), (1, 2)):
        if abs(t[i, j] / scale - t[j, i] / scale) > SYMMETRY_RTOL:
            raise ValueError(
                f"inertia tensor must be symmetric: [{i}][{j}] = {t[i, j]:g} but "
                f"[{j}][{i}] = {t[j, i]:g}"
            )
    unit = t / scale  # entries of magnitude <= 1: no overflow near 1e308, no underflow
    moments = [float(v) * scale for v in np.linalg.eigvalsh(0.5 * (unit + unit.T))]
    if not all(math.isfinite(v) for v in moments):
        raise ValueError(f"principal moments of inertia overflow: {_fmt(moments)} kg m^2")
    if moments[0] <= 0.0:
        raise ValueError(
            "inertia tensor must be positive definite; its principal moments are "
            f"{_fmt(moments)} kg m^2"
        )
    if moments[0] + moments[1] < moments[2] * (1.0 - SYMMETRY_RTOL):
        raise ValueError(
            "principal moments of inertia must satisfy the triangle inequality "
            f"I1 + I2 >= I3 (no real mass distribution has them otherwise); got {_fmt(moments)} "
            "kg m^2"
        )
    return rows


def _fmt(values: Any) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in values) + ")"


InertiaTensor = Annotated[
    tuple[_InertiaRow, _InertiaRow, _InertiaRow],
    BeforeValidator(array_of(3)),
    AfterValidator(check_inertia),
]
"""Symmetric positive-definite inertia tensor about the centre of mass, global axes
[kg m^2]."""


def check_unique(names: list[tuple[str, tuple[str | int, ...]]], what: str) -> None:
    """Raise for the first name that occurs twice.

    Parameters
    ----------
    names : list of (str, loc)
        Each name with the location of its field.
    what : str
        What the names denote, for the message (``"body name"``).

    Raises
    ------
    FieldValueError
        At the location of the second occurrence.
    """
    seen: dict[str, tuple[str | int, ...]] = {}
    for name, loc in names:
        if name in seen:
            raise FieldValueError(
                f"duplicate {what} {show(name)} (also at {format_loc(seen[name])})", loc
            )
        seen[name] = loc


def check_amplitude_table(
    abscissa: tuple[float, ...], amplitude: tuple[float, ...], key: str, what: str, one: str
) -> None:
    """A table of amplitudes against frequency or speed: one amplitude per row, `abscissa`
    strictly increasing from ≥ 0, amplitudes finite and ≥ 0.

    Parameters
    ----------
    abscissa, amplitude : tuple of float
        The two columns.
    key : str
        Field name of `abscissa` (``frequency_hz``, ``speed_hz``).
    what, one : str
        Plural and singular noun for messages (``frequencies``, ``frequency``).

    Raises
    ------
    FieldValueError
        Located at the offending field (and row).
    """
    from itertools import pairwise

    from mountopt.model.errors import FieldValueError

    if len(amplitude) != len(abscissa):
        raise FieldValueError(f"amplitude needs one value per {one}", ("amplitude",))
    if any(b <= a for a, b in pairwise(abscissa)):
        raise FieldValueError(f"{what} must increase strictly", (key,))
    if abscissa[0] < 0:
        raise FieldValueError(f"{what} must be ≥ 0", (key, 0))
    for i, a in enumerate(amplitude):
        if not (math.isfinite(a) and a >= 0):
            raise FieldValueError("amplitudes must be finite and ≥ 0", ("amplitude", i))
