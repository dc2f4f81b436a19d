"""A mount's inclination: ``tilt = { axis = [...], angle = "20 deg", min = ..., max = ... }``.

The tilt turns the mount's local axes (its ``axes``, local y the load axis) about a horizontal
axis through the mount point. ``angle`` is the design as written (``analyze``); ``min``/``max``
are the continuous freedom and ``angles`` the discrete choices of the optimiser.
"""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import BaseModel, Field, model_validator

from mountopt.model.errors import FieldValueError
from mountopt.model.fields import STRICT, Direction
from mountopt.model.units import Angle

__all__ = ["MAX_TILT_RAD", "Tilt"]

MAX_TILT_RAD = math.pi / 2
"""Largest tilt magnitude [rad] (90°); a larger number is almost surely degrees written as
radians."""


def _deg(value: float) -> str:
    return f"{math.degrees(value):.4g}°"


class Tilt(BaseModel):
    """Inclination of a mount about a horizontal axis.

    Attributes
    ----------
    axis : tuple of 3 float
        Unit axis of the rotation, horizontal (perpendicular to the problem's vertical) [-].
        Mirror-paired mounts share the angle; give the mirror image its mirrored axis.
    angle : float or None
        Tilt of the design as written, |angle| <= 90° [rad]; if absent, `min` (else 0).
    min, max : float or None
        Range the optimiser may choose the angle in, min <= max [rad]; both or neither.
    angles : tuple of float or None
        Discrete angles the optimiser may choose from, unique [rad].
    """

    model_config = STRICT

    axis: Direction
    angle: Angle | None = None
    min: Angle | None = None
    max: Angle | None = None
    angles: Annotated[tuple[Angle, ...], Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _check(self) -> Tilt:
        values = [("angle", self.angle), ("min", self.min), ("max", self.max)]
        values += [(("angles", i), a) for i, a in enumerate(self.angles or ())]
        for key, value in values:
            if value is not None and abs(value) > MAX_TILT_RAD + 1e-12:
                raise FieldValueError(
                    f"a tilt of {value:g} rad ({_deg(value)}) is beyond 90°: numbers are "
                    'radians; write degrees as a string such as "30 deg"',
                    key if isinstance(key, tuple) else (key,),
                )
        if (self.min is None) != (self.max is None):
            raise FieldValueError(
                "min and max go together", ("max" if self.max is None else "min",)
            )
        if self.min is not None and self.max is not None:
            if self.min > self.max:
                raise FieldValueError(
                    f"min ({_deg(self.min)}) must not exceed max ({_deg(self.max)})", ("min",)
                )
            if self.angle is not None and not self.min <= self.angle <= self.max:
                raise FieldValueError(
                    f"angle {_deg(self.angle)} lies outside [{_deg(self.min)}, {_deg(self.max)}]",
                    ("angle",),
                )
        if self.angles is not None:
            for i, a in enumerate(self.angles):
                if any(abs(a - b) < 1e-12 for b in self.angles[:i]):
                    raise FieldValueError(f"angle {_deg(a)} is listed twice", ("angles", i))
        return self

    @property
    def design_angle(self) -> float:
        """Angle of the design as written: `angle`, else `min`, else the first of `angles`,
        else 0 [rad]."""
        for value in (self.angle, self.min, (self.angles or (None,))[0]):
            if value is not None:
                return float(value)
        return 0.0


def check_tilts(mounts, vertical: str, objective: str = "", torque_axis=None) -> None:
    """Every tilt axis is horizontal: perpendicular to the problem's vertical (to 1e-9); the
    roll-decoupling objectives have a torque axis and something free to choose.

    Raises
    ------
    FieldValueError
        Located at ``mounts[i].tilt.axis`` or ``design.objective``.
    """
    if objective in ("focalisation", "roll_decoupling"):
        if torque_axis is None:
            raise FieldValueError(
                f"the {objective} objective needs analysis.torque_axis (the crank or spindle axis)",
                ("design", "objective"),
            )
        if not any(
            m.region is not None or (m.tilt is not None and m.tilt.min is not None) for m in mounts
        ):
            raise FieldValueError(
                f"the {objective} objective needs a mount with tilt min/max or a region",
                ("design", "objective"),
            )
    index = "xyz".index(vertical)
    for i, mount in enumerate(mounts):
        if mount.tilt is not None and abs(mount.tilt.axis[index]) > 1e-9:
            raise FieldValueError(
                f"the tilt axis must be horizontal (its {vertical} component is "
                f"{mount.tilt.axis[index]:g} of the unit vector)",
                ("mounts", i, "tilt", "axis"),
            )
