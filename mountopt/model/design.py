"""The ``[design]`` table: objective and constraints of ``mountopt solve``."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, BeforeValidator, Field, model_validator

from mountopt.model.errors import FieldValueError, show
from mountopt.model.fields import STRICT, Name, Point, array_of
from mountopt.model.units import Angle, Dimensionless, Frequency, Length

__all__ = ["Design"]

_NamePair = Annotated[tuple[Name, Name], BeforeValidator(array_of(2))]


def _check_band(value: tuple[float, float]) -> tuple[float, float]:
    if not 0.0 <= value[0] < value[1]:
        raise ValueError(f"need 0 <= f1 < f2 (got [{value[0]:g}, {value[1]:g}] Hz)")
    return value


_Band = Annotated[
    tuple[Frequency, Frequency], BeforeValidator(array_of(2)), AfterValidator(_check_band)
]


class Design(BaseModel):
    """Objective and constraints of ``solve``.

    Attributes
    ----------
    objective : {"transmissibility", "floor_force", "displacement", "cost", \
"floor_transmissibility", "floor_motion", "decoupling", "focalisation", "roll_decoupling"}
        What ``solve`` minimises; ``floor_force`` is the largest total floor force over a
        cycle, over every operating range, order and excitation [N]; ``focalisation``
        (elastic centre on the torque-roll axis) and ``roll_decoupling`` (roll about it a
        mode) choose free tilt angles and positions for the types as written
        (:mod:`mountopt.optimize.roll`).
    isolation_ratio : float
        Required speed_range[0] / f for every suspension mode, > 1 [-].
    max_static_deflection : float or None
        Largest allowed static deflection of any mount, > 0 [m].
    max_tilt : float or None
        Largest allowed static tilt of the machine, > 0 [rad].
    pairs : tuple of (str, str)
        Mount pairs that must take the same type.
    point : tuple of 3 float or None
        Point whose displacement the ``"displacement"`` objective minimises [m].
    point_body : str or None
        The body `point` belongs to (given together with `point`).
    max_transmissibility : float or None
        Upper bound on the largest total floor-force ratio over the running speeds [-].
    max_displacement : float or None
        Upper bound on the largest displacement amplitude of `point` over the running
        speeds [m] (needs `point`).
    max_floor_motion : float or None
        Upper bound on the largest displacement amplitude of `point` under the floor
        excitations [m] (passive isolation; needs `point`).
    objective_band : tuple of 2 float or None
        [f1, f2] with 0 <= f1 < f2 [Hz]: the frequencies over which the floor-motion figures
        (the ``floor_transmissibility`` and ``floor_motion`` objectives, ``max_floor_motion``)
        are evaluated, 101 points; None: the floor spectrum's table, or the analysis band for
        a constant amplitude.
    min_decoupling : float or None
        Every suspension mode must have at least this share of its machine-level kinetic
        energy (its best-fitting rigid motion of the whole machine about the CoG) in one
        coordinate, in (0, 1] [-].
    """

    model_config = STRICT

    objective: Literal[
        "transmissibility",
        "floor_force",
        "displacement",
        "cost",
        "floor_transmissibility",
        "floor_motion",
        "decoupling",
        "focalisation",
        "roll_decoupling",
    ] = "transmissibility"
    isolation_ratio: Annotated[Dimensionless, Field(gt=1.0)] = math.sqrt(2.0)
    max_static_deflection: Annotated[Length, Field(gt=0.0)] | None = None
    max_tilt: Annotated[Angle, Field(gt=0.0)] | None = None
    pairs: tuple[_NamePair, ...] = ()
    point: Point | None = None
    point_body: Name | None = None
    max_transmissibility: Annotated[Dimensionless, Field(gt=0.0)] | None = None
    max_displacement: Annotated[Length, Field(gt=0.0)] | None = None
    max_floor_motion: Annotated[Length, Field(gt=0.0)] | None = None
    min_decoupling: Annotated[Dimensionless, Field(gt=0.0, le=1.0)] | None = None
    objective_band: _Band | None = None

    @model_validator(mode="after")
    def _check_point(self) -> Design:
        if (self.point is None) != (self.point_body is None):
            missing = "point" if self.point is None else "point_body"
            raise FieldValueError(
                "required key is missing: point and point_body go together", (missing,)
            )
        if self.max_displacement is not None and self.point is None:
            raise FieldValueError(
                "required key is missing: max_displacement needs point and point_body",
                ("point",),
            )
        if self.max_floor_motion is not None and self.point is None:
            raise FieldValueError(
                "required key is missing: max_floor_motion needs point and point_body",
                ("point",),
            )
        if self.objective in ("floor_transmissibility", "floor_motion") and self.point is None:
            raise FieldValueError(
                f"required key is missing: the {self.objective} objective needs point and "
                "point_body",
                ("point",),
            )
        if self.objective == "displacement" and self.point is None:
            raise FieldValueError(
                "required key is missing: the displacement objective needs point and point_body",
                ("point",),
            )
        for i, (a, b) in enumerate(self.pairs):
            if a == b:
                raise FieldValueError(f"pairs mount {show(a)} with itself", ("pairs", i))
        return self
