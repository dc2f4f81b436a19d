"""Problem file schema (DESIGN §3), its parts: bodies, boxes, joints, regions, mounts, analysis.

The tables a :class:`~mountopt.model.problem.Problem` is made of, each mirroring its TOML table
one to one with the file's key names; after validation every number is a plain float in SI
units, every vector a tuple. The problem itself (names, references, catalogue binding, the
library API) is in :mod:`mountopt.model.problem`, which re-exports these names.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    StrictInt,
    model_validator,
)

from mountopt.model.edit import check_factor
from mountopt.model.errors import (
    FieldValueError,
    show,
)
from mountopt.model.fields import (
    STRICT,
    Axes,
    Damping3,
    Direction,
    InertiaTensor,
    Matrix3,
    Name,
    Point,
    RotationalDamping3,
    RotationalStiffness3,
    Size,
    Stiffness3,
    array_of,
    check_unique,
)
from mountopt.model.tilt import Tilt
from mountopt.model.units import (
    Density,
    Dimensionless,
    Frequency,
    Mass,
)

__all__ = [
    "DOF_NAMES",
    "MAX_POINTS",
    "Analysis",
    "Body",
    "Box",
    "Joint",
    "Mount",
    "Region",
    "default_axes",
]

MAX_POINTS = 100_000
"""Largest response grid: responses of every mount and location are held in memory."""

DOF_NAMES = ("x", "y", "z", "rx", "ry", "rz")
"""Coordinate names of one body, in the order of the kernel's 6-vectors."""
Dof = Literal["x", "y", "z", "rx", "ry", "rz"]
Vertical = Literal["x", "y", "z"]

_ZERO3 = (0.0, 0.0, 0.0)
_IDENTITY: Matrix3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_DEFAULT_AXES: dict[str, Matrix3] = {
    "y": _IDENTITY,
    "z": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0)),
    "x": ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
}


def default_axes(vertical: str) -> Matrix3:
    """Return the default element frame: right-handed, local y along the vertical.

    Parameters
    ----------
    vertical : {"x", "y", "z"}
        The problem's vertical axis.

    Returns
    -------
    tuple of 3 tuples of 3 float
        Rows are the local x, y, z axes in global coordinates [-].
    """
    return _DEFAULT_AXES[vertical]


_PositiveMass = Annotated[Mass, Field(gt=0.0)]
_PositiveDensity = Annotated[Density, Field(gt=0.0)]
_NonNegFrequency = Annotated[Frequency, Field(ge=0.0)]
_NamePair = Annotated[tuple[Name, Name], BeforeValidator(array_of(2))]


class Box(BaseModel):
    """A homogeneous rectangular block, edges along the global axes.

    Attributes
    ----------
    size : tuple of 3 float
        Edge lengths (a_x, a_y, a_z), each > 0 [m].
    center : tuple of 3 float
        Centre of the block (and of its mass) [m].
    """

    model_config = STRICT

    size: Size
    center: Point


class Body(BaseModel):
    """A rigid body: either a box with a density or explicit mass properties.

    Exactly one of two forms is set: ``box`` and ``density`` (then ``mass``, ``cog`` and
    ``inertia`` are None), or ``mass``, ``cog`` and ``inertia`` (then ``box`` and ``density``
    are None). Test with ``body.box is None``.

    Attributes
    ----------
    name : str
        Unique among the bodies.
    box : Box or None
        The block's geometry.
    density : float or None
        Density of the block, > 0 [kg/m^3].
    mass : float or None
        Mass, > 0 [kg].
    cog : tuple of 3 float or None
        Centre of mass [m].
    inertia : tuple of 3 tuples of 3 float or None
        Inertia tensor about the centre of mass in global axes, symmetric, positive definite,
        principal moments obeying the triangle inequality [kg m^2].
    """

    model_config = STRICT

    name: Name
    box: Box | None = None
    density: _PositiveDensity | None = None
    mass: _PositiveMass | None = None
    cog: Point | None = None
    inertia: InertiaTensor | None = None

    @model_validator(mode="after")
    def _check_form(self) -> Body:
        box_keys = [k for k in ("box", "density") if getattr(self, k) is not None]
        explicit_keys = [k for k in ("mass", "cog", "inertia") if getattr(self, k) is not None]
        if box_keys and explicit_keys:
            raise FieldValueError(
                f"{explicit_keys[0]} cannot be combined with {' and '.join(box_keys)}: give "
                "either box + density or mass + cog + inertia",
                (explicit_keys[0],),
            )
        if box_keys:
            for key in ("box", "density"):
                if key not in box_keys:
                    raise FieldValueError(
                        f"required key is missing: a body with {box_keys[0]} needs box and density",
                        (key,),
                    )
            self._check_box_mass()
        elif explicit_keys:
            for key in ("mass", "cog", "inertia"):
                if key not in explicit_keys:
                    raise FieldValueError(
                        f"required key is missing: a body with {explicit_keys[0]} needs mass, "
                        "cog and inertia",
                        (key,),
                    )
        else:
            raise FieldValueError("give either box + density or mass + cog + inertia")
        return self

    def _check_box_mass(self) -> None:
        """The box's mass and principal moments must be finite and > 0 in floating point."""
        assert self.box is not None and self.density is not None
        ax, ay, az = self.box.size
        mass = self.density * ax * ay * az
        moments = (ay * ay + az * az, ax * ax + az * az, ax * ax + ay * ay)
        inertia = [mass / 12.0 * m for m in moments]
        if not all(math.isfinite(v) and v > 0.0 for v in (mass, *inertia)):
            raise FieldValueError(
                f"the box's mass ({mass:g} kg) or moments of inertia "
                f"({', '.join(f'{v:g}' for v in inertia)} kg m^2) are not finite positive "
                "numbers: density and size are too large or too small",
                ("density",),
            )


def _check_some_stiffness(value: tuple[float, float, float]) -> tuple[float, float, float]:
    if not any(v > 0.0 for v in value):
        raise ValueError("at least one stiffness component must be greater than 0")
    return value


SomeStiffness3 = Annotated[Stiffness3, AfterValidator(_check_some_stiffness)]


class Joint(BaseModel):
    """An elastic link between two bodies.

    Attributes
    ----------
    name : str
        Unique among joints and mounts.
    bodies : tuple of 2 str
        The bodies joined (first end, second end); different.
    at : tuple of 3 float
        The point of the link [m].
    stiffness : tuple of 3 float
        Along local x, y, z, each >= 0, at least one > 0 [N/m].
    damping : tuple of 3 float
        Along local x, y, z [N s/m]; zeros if absent.
    rotational_stiffness : tuple of 3 float
        About local x, y, z [N m/rad]; zeros if absent.
    rotational_damping : tuple of 3 float
        About local x, y, z [N m s/rad]; zeros if absent.
    axes : tuple of 3 tuples of 3 float
        Rows = local x, y, z in global coordinates; if absent, :func:`default_axes` of the
        problem's vertical (the identity for ``vertical = "y"``).
    """

    model_config = STRICT

    name: Name
    bodies: _NamePair
    at: Point
    stiffness: SomeStiffness3
    damping: Damping3 = _ZERO3
    rotational_stiffness: RotationalStiffness3 = _ZERO3
    rotational_damping: RotationalDamping3 = _ZERO3
    axes: Axes = _IDENTITY

    @model_validator(mode="after")
    def _check_bodies(self) -> Joint:
        if self.bodies[0] == self.bodies[1]:
            raise FieldValueError(
                f"a joint must join two different bodies (both are {show(self.bodies[0])})",
                ("bodies",),
            )
        return self


class Region(BaseModel):
    """An axis-aligned box in which a mount's position may move.

    Attributes
    ----------
    min : tuple of 3 float
        Lower corner [m].
    max : tuple of 3 float
        Upper corner, >= `min` componentwise [m].
    """

    model_config = STRICT

    min: Point
    max: Point

    @model_validator(mode="after")
    def _check_order(self) -> Region:
        for axis, lo, hi in zip("xyz", self.min, self.max, strict=True):
            if lo > hi:
                raise FieldValueError(
                    f"min must not exceed max on any axis ({axis}: min {lo:g} > max {hi:g})"
                )
        return self


_EXPLICIT_EXTRAS = ("damping", "rotational_stiffness", "rotational_damping")


class Mount(BaseModel):
    """An elastic support between a body and the floor.

    Attributes
    ----------
    name : str
        Unique among joints and mounts.
    body : str
        The body supported.
    at : tuple of 3 float
        The mount's point [m].
    type : str or None
        Catalogue type of the design as written.
    stiffness : tuple of 3 float or None
        Explicit stiffness along local x, y, z instead of a type [N/m].
    damping : tuple of 3 float or None
        Explicit damping along local x, y, z [N s/m] (only with `stiffness`).
    rotational_stiffness : tuple of 3 float or None
        Explicit, about local x, y, z [N m/rad] (only with `stiffness`).
    rotational_damping : tuple of 3 float or None
        Explicit, about local x, y, z [N m s/rad] (only with `stiffness`).
    axes : tuple of 3 tuples of 3 float
        Rows = local x, y, z in global coordinates; local y is the load axis. If absent,
        :func:`default_axes` of the problem's vertical.
    types : tuple of str or None
        Candidate catalogue types for ``solve`` and ``sweep``; non-empty, unique.
    region : Region or None
        Where ``solve`` may move the mount.
    stiffness_scale : float
        Factor on the stiffness of whichever type the mount takes (or of its explicit
        stiffness), > 0 [-]; default 1. See :func:`mountopt.model.edit.scaled_type`.
    tilt : Tilt or None
        Inclination of the local axes about a horizontal axis (:mod:`mountopt.model.tilt`).
    """

    model_config = STRICT

    name: Name
    body: Name
    at: Point
    type: Name | None = None
    stiffness: SomeStiffness3 | None = None
    damping: Damping3 | None = None
    rotational_stiffness: RotationalStiffness3 | None = None
    rotational_damping: RotationalDamping3 | None = None
    axes: Axes = _IDENTITY
    types: Annotated[tuple[Name, ...], Field(min_length=1)] | None = None
    region: Region | None = None
    stiffness_scale: Annotated[Dimensionless, AfterValidator(check_factor)] = 1.0
    tilt: Tilt | None = None

    @model_validator(mode="after")
    def _check_definition(self) -> Mount:
        if self.type is not None and self.stiffness is not None:
            raise FieldValueError(
                "give either type or explicit stiffness, not both", ("stiffness",)
            )
        for key in _EXPLICIT_EXTRAS:
            if getattr(self, key) is None:
                continue
            if self.type is not None:
                raise FieldValueError(
                    f"{key} comes from the catalogue type {show(self.type)}; remove it, or give "
                    "explicit stiffness instead of type",
                    (key,),
                )
            if self.stiffness is None:
                raise FieldValueError(f"explicit {key} needs explicit stiffness", (key,))
        if self.type is None and self.stiffness is None and self.types is None:
            raise FieldValueError("a mount needs type, stiffness or types")
        if self.types is not None:
            check_unique([(t, ("types", i)) for i, t in enumerate(self.types)], "candidate type")
        return self

    @property
    def design_type(self) -> str | None:
        """Catalogue type of the design as written: `type`, else the first of `types`."""
        if self.type is not None:
            return self.type
        if self.stiffness is None and self.types:
            return self.types[0]
        return None


def _check_speeds(value: tuple[float, float]) -> tuple[float, float]:
    if not value[0] < value[1]:
        raise ValueError(f"speeds must be [lo, hi] with lo < hi (got {list(value)} Hz)")
    return value


def _check_band(value: tuple[float, float]) -> tuple[float, float]:
    if not value[0] < value[1]:
        raise ValueError(f"band must be [f_lo, f_hi] with f_lo < f_hi (got {list(value)} Hz)")
    return value


class Analysis(BaseModel):
    """What ``analyze`` computes.

    Attributes
    ----------
    dofs : tuple of str
        Coordinates kept for every body, from x y z rx ry rz, unique; default all six.
    band : tuple of 2 float
        Frequency range of the responses, 0 <= f_lo < f_hi [Hz].
    points : int
        Number of grid points in `band`, 2 to 100 000.
    torque_axis : tuple of 3 float or None
        Axis of the machine's driving torque (spindle, crank), for the torque-roll axis [-].
    speeds : tuple of 2 float or None
        Running speeds over which the responses to speed-dependent excitations (unbalance,
        amplitude tables, orders other than 1) are computed, 0 <= lo < hi [Hz]; by default the
        lowest to highest speed of the operations the excitation acts in, else `band`.
    """

    model_config = STRICT

    dofs: Annotated[tuple[Dof, ...], Field(min_length=1)] = DOF_NAMES
    band: Annotated[
        tuple[_NonNegFrequency, _NonNegFrequency],
        BeforeValidator(array_of(2)),
        AfterValidator(_check_band),
    ] = (0.0, 50.0)
    points: Annotated[StrictInt, Field(ge=2, le=MAX_POINTS)] = 501
    torque_axis: Direction | None = None
    speeds: (
        Annotated[
            tuple[_NonNegFrequency, _NonNegFrequency],
            BeforeValidator(array_of(2)),
            AfterValidator(_check_speeds),
        ]
        | None
    ) = None

    @model_validator(mode="after")
    def _check_dofs(self) -> Analysis:
        check_unique([(d, ("dofs", i)) for i, d in enumerate(self.dofs)], "coordinate")
        return self
