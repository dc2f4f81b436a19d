"""Problem file schema (DESIGN §3): bodies, joints, mounts, analysis, excitations, design.

The classes mirror the TOML tables one to one and use the file's key names. After validation
every number is a plain float in SI units, every vector a tuple. A :class:`Problem` checks its
own names and references; mount types are checked against the catalogues by
:func:`bind_catalog`, which the loaders in :mod:`mountopt.model.loading` call. The library
API of a problem (``from_dict``, ``to_dict``, ``with_*``) is a separate block at the end of
:class:`Problem`; its work is in :mod:`mountopt.model.edit`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    PrivateAttr,
    StrictInt,
    model_validator,
)

from mountopt.model.catalog import Catalog, ResolvedMountType
from mountopt.model.design import Design
from mountopt.model.edit import check_factor, scaled_type
from mountopt.model.errors import (
    FieldValueError,
    InputError,
    UnknownTypeError,
    show,
    unknown_name_message,
)
from mountopt.model.excitation import (
    Excitation,
    Operation,
    check_operations,
    named_operations,
    validate_operation,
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
from mountopt.model.passive import (
    FloorExcitation,
    Location,
    RelativeMotion,
    check_wave_directions,
)
from mountopt.model.tilt import Tilt, check_tilts
from mountopt.model.units import (
    Density,
    Dimensionless,
    Frequency,
    Mass,
)

__all__ = [
    "DOF_NAMES",
    "LOADER_CONTEXT",
    "Analysis",
    "Body",
    "Box",
    "Design",
    "Excitation",
    "Joint",
    "Mount",
    "Operation",
    "Problem",
    "Region",
    "bind_catalog",
    "default_axes",
]

LOADER_CONTEXT = {"mountopt_loader": True}
"""Validation context of the loaders: they resolve and bind the catalogues themselves."""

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


class Problem(BaseModel):
    """A whole problem file (DESIGN §3).

    Load it with :func:`mountopt.model.load_problem` or build it with :meth:`from_dict`;
    both load the catalogues. A ``Problem`` built directly (``Problem(**data)`` or
    ``Problem.model_validate``) loads its ``catalogs`` relative to the current folder. It is
    immutable: :meth:`with_types`, :meth:`with_positions` and :meth:`with_stiffness_scale`
    return edited, validated copies; :meth:`to_dict` gives its data back.

    Attributes
    ----------
    name : str
        Title of the problem.
    vertical : {"x", "y", "z"}
        The vertical axis; gravity acts towards minus this axis.
    catalogs : tuple of str
        Catalogue files, relative to the problem file, or names of shipped catalogues.
    bodies : tuple of Body
        At least one; names unique.
    joints : tuple of Joint
        Elastic links between bodies.
    mounts : tuple of Mount
        At least one; joint and mount names unique together.
    analysis : Analysis
        What ``analyze`` computes.
    excitations : tuple of Excitation
        Harmonic forces; names unique.
    operation : Operation or tuple of Operation or None
        Running speeds as written: one ``[operation]`` table or a ``[[operation]]`` list;
        :attr:`operations` gives both forms as a list.
    design : Design
        Objective and constraints of ``solve``.
    path : pathlib.Path or None
        The problem file, if loaded from one.
    catalog : Catalog
        The mount types of the problem's catalogues.
    """

    model_config = STRICT

    name: Name
    vertical: Vertical = "y"
    catalogs: tuple[Name, ...] = ()
    bodies: Annotated[tuple[Body, ...], Field(min_length=1)]
    joints: tuple[Joint, ...] = ()
    mounts: Annotated[tuple[Mount, ...], Field(min_length=1)]
    analysis: Analysis = Field(default_factory=Analysis)
    excitations: tuple[Excitation, ...] = ()
    floor_excitations: tuple[FloorExcitation, ...] = ()
    locations: tuple[Location, ...] = ()
    relative_motions: tuple[RelativeMotion, ...] = ()
    operation: Operation | tuple[Operation, ...] | None = None
    design: Design = Field(default_factory=Design)

    _path: Path | None = PrivateAttr(default=None)
    _floor_spectra: dict = PrivateAttr(default_factory=dict)
    _catalog: Catalog = PrivateAttr(default_factory=Catalog)
    _catalog_sources: tuple = PrivateAttr(default=())
    _base_dir: Path | None = PrivateAttr(default=None)

    @model_validator(mode="before")
    @classmethod
    def _default_axes(cls, data: Any) -> Any:
        """Give joints and mounts without ``axes`` the frame of the problem's vertical."""
        vertical = data.get("vertical", "y") if isinstance(data, dict) else None
        if not isinstance(vertical, str) or vertical not in _DEFAULT_AXES:
            return data  # the field validators report a bad vertical
        axes = _DEFAULT_AXES[data.get("vertical", "y")]
        data = dict(data)
        if "operation" in data:
            try:
                data["operation"] = validate_operation(data["operation"])
            except FieldValueError as error:
                raise FieldValueError(str(error), ("operation", *error.loc)) from None
        for key in ("joints", "mounts"):
            items = data.get(key)
            if isinstance(items, list | tuple):
                data[key] = [
                    {**item, "axes": axes}
                    if isinstance(item, dict) and "axes" not in item
                    else item
                    for item in items
                ]
        return data

    @model_validator(mode="after")
    def _check_references(self) -> Problem:
        check_unique(
            [(b.name, ("bodies", i, "name")) for i, b in enumerate(self.bodies)], "body name"
        )
        check_unique(
            [(j.name, ("joints", i, "name")) for i, j in enumerate(self.joints)]
            + [(m.name, ("mounts", i, "name")) for i, m in enumerate(self.mounts)],
            "element name",
        )
        check_unique(
            [(e.name, ("excitations", i, "name")) for i, e in enumerate(self.excitations)],
            "excitation name",
        )
        check_unique(
            [
                (e.name, ("floor_excitations", i, "name"))
                for i, e in enumerate(self.floor_excitations)
            ],
            "floor excitation name",
        )
        check_unique(
            [(e.name, ("locations", i, "name")) for i, e in enumerate(self.locations)],
            "location name",
        )
        check_unique(
            [
                (e.name, ("relative_motions", i, "name"))
                for i, e in enumerate(self.relative_motions)
            ],
            "relative motion name",
        )
        check_wave_directions(self.floor_excitations, self.vertical)
        locations = [loc.name for loc in self.locations]
        for i, rel in enumerate(self.relative_motions):
            for k, name in enumerate(rel.between):
                if name not in locations:
                    raise FieldValueError(
                        unknown_name_message("location", name, locations),
                        ("relative_motions", i, "between", k),
                    )
            if rel.between[0] == rel.between[1]:
                raise FieldValueError(
                    "relative motion between a location and itself",
                    ("relative_motions", i, "between"),
                )
        bodies = [b.name for b in self.bodies]
        refs: list[tuple[str, tuple[str | int, ...]]] = []
        for i, j in enumerate(self.joints):
            refs += [(j.bodies[k], ("joints", i, "bodies", k)) for k in (0, 1)]
        refs += [(m.body, ("mounts", i, "body")) for i, m in enumerate(self.mounts)]
        refs += [(e.body, ("excitations", i, "body")) for i, e in enumerate(self.excitations)]
        refs += [(e.body, ("locations", i, "body")) for i, e in enumerate(self.locations)]
        if self.design.point_body is not None:
            refs.append((self.design.point_body, ("design", "point_body")))
        for name, loc in refs:
            if name not in bodies:
                raise FieldValueError(unknown_name_message("body", name, bodies), loc)
        check_operations(self.operation, self.excitations)
        check_tilts(self.mounts, self.vertical, self.design.objective, self.analysis.torque_axis)
        mounts = [m.name for m in self.mounts]
        for i, pair in enumerate(self.design.pairs):
            for k, name in enumerate(pair):
                if name not in mounts:
                    raise FieldValueError(
                        unknown_name_message("mount", name, mounts), ("design", "pairs", i, k)
                    )
        return self

    @property
    def operations(self) -> tuple[Operation, ...]:
        """The operating ranges as a list, each named (``"operation"`` for a single table)."""
        return named_operations(self.operation)

    @property
    def path(self) -> Path | None:
        """The problem file, or None for a problem built from data."""
        return self._path

    def floor_spectrum(self, excitation: FloorExcitation) -> tuple[tuple[float, ...], ...] | None:
        """(frequency_hz, amplitude, quantity) of a floor excitation given as a table or file."""
        if excitation.spectrum is not None:
            s = excitation.spectrum
            return s.frequency_hz, s.amplitude, s.quantity
        return self._floor_spectra.get(excitation.name)

    @property
    def catalog(self) -> Catalog:
        """The mount types of the problem's catalogues."""
        return self._catalog

    def body(self, name: str) -> Body:
        """Return the body called `name`.

        Parameters
        ----------
        name : str
            A body name.

        Returns
        -------
        Body
            The body.

        Raises
        ------
        KeyError
            If there is no such body.
        """
        for b in self.bodies:
            if b.name == name:
                return b
        raise KeyError(unknown_name_message("body", name, [b.name for b in self.bodies]))

    def mount(self, name: str) -> Mount:
        """Return the mount called `name`.

        Parameters
        ----------
        name : str
            A mount name.

        Returns
        -------
        Mount
            The mount.

        Raises
        ------
        KeyError
            If there is no such mount.
        """
        for m in self.mounts:
            if m.name == name:
                return m
        raise KeyError(unknown_name_message("mount", name, [m.name for m in self.mounts]))

    def mount_type(self, mount: Mount | str) -> ResolvedMountType | None:
        """Return the catalogue type of a mount in the design as written.

        Parameters
        ----------
        mount : Mount or str
            A mount of this problem, or its name.

        Returns
        -------
        ResolvedMountType or None
            The type named by `type`, else by the first of `types`, its stiffness times the
            mount's ``stiffness_scale``; None for a mount with explicit stiffness.
        """
        if isinstance(mount, str):
            mount = self.mount(mount)
        name = mount.design_type
        if name is None:
            return None
        return scaled_type(self._catalog.lookup(name), mount.stiffness_scale)

    def mount_properties(self, mount: Mount | str) -> ResolvedMountType:
        """Return a mount's element properties in the design as written.

        Parameters
        ----------
        mount : Mount or str
            A mount of this problem, or its name.

        Returns
        -------
        ResolvedMountType
            The catalogue type (see :meth:`mount_type`) or, for explicit stiffness, a type
            named after the mount holding the explicit values (zeros where absent, family
            ``""``, ``catalog_file`` the problem file).
        """
        if isinstance(mount, str):
            mount = self.mount(mount)
        found = self.mount_type(mount)
        if found is not None:
            return found
        assert mount.stiffness is not None  # guaranteed by Mount._check_definition
        scale = mount.stiffness_scale
        return ResolvedMountType(
            name=mount.name,
            stiffness=_times(mount.stiffness, scale),
            damping=mount.damping or _ZERO3,
            loss_factor=_ZERO3,
            rotational_stiffness=_times(mount.rotational_stiffness or _ZERO3, scale),
            rotational_damping=mount.rotational_damping or _ZERO3,
            load_range=None,
            force_deflection=None,
            dynamic_ratio=1.0,
            shore_a=None,
            price=None,
            source="explicit values in the problem file",
            family="",
            catalog_file=str(self._path or ""),
        )

    # ------------------------------------------------------------------------------------
    # Library API for design studies (DESIGN §8). The work is done in mountopt.model.edit
    # (and mountopt.model.loading); these methods are its front door.
    # ------------------------------------------------------------------------------------

    def model_post_init(self, context: Any, /) -> None:
        """Bind the catalogues of a problem built directly, ``Problem(name=..., ...)``.

        The loaders bind catalogues themselves (they pass :data:`LOADER_CONTEXT`); a problem
        built directly or with ``model_validate`` gets its ``catalogs`` loaded here, paths
        relative to the current folder, errors as :class:`InputError` labelled
        ``<problem>``. Prefer :meth:`from_dict`, which takes the folder of the paths.
        """
        loader = isinstance(context, dict) and context.get("mountopt_loader", False)
        if loader or not self.catalogs:
            return
        from mountopt.model.loading import bind_sources

        bind_sources(self, Path("."), "<problem>", None)

    @classmethod
    def from_dict(
        cls, data: Mapping[str, Any], base_dir: str | os.PathLike[str] = "."
    ) -> Problem:
        """Build a validated problem from the data of a problem file.

        Parameters
        ----------
        data : mapping
            The keys of a problem file (DESIGN §3), SI units or unit strings. ``catalogs``
            may mix file paths (relative to `base_dir`), names of shipped catalogues
            (``"es"``, ``"es-hardness"``) and :class:`~mountopt.model.catalog.Catalog`
            objects (:func:`mountopt.load_catalog`, or built in code).
        base_dir : str or os.PathLike
            The folder relative paths are read from (default: the current folder).

        Returns
        -------
        Problem
            The problem with its catalogue bound; ``path`` is None.

        Raises
        ------
        InputError
            Labelled ``<problem>``, naming the field, as for a file.

        Examples
        --------
        >>> p = mountopt.Problem.from_dict(data, base_dir="problems")  # doctest: +SKIP
        """
        from mountopt.model.edit import problem_from_dict

        return problem_from_dict(data, base_dir)

    def to_dict(self) -> dict[str, Any]:
        """The data of a problem file that gives this problem again.

        ``Problem.from_dict(p.to_dict()) == p`` from any folder: catalogue and spectrum
        paths are absolute, shipped catalogues stay names, catalogue objects stay objects.

        Returns
        -------
        dict
            Plain lists, dicts, floats and strings (SI units); absent values left out.
        """
        from mountopt.model.edit import problem_to_dict

        return problem_to_dict(self)

    def with_types(self, types: Mapping[str, str]) -> Problem:
        """A new validated problem in which the named mounts take the given types.

        Parameters
        ----------
        types : mapping of str to str
            Mount name → catalogue type, e.g. ``{"M1": "ES 4x50"}``.

        Returns
        -------
        Problem
            The edited copy (see :func:`mountopt.model.edit.with_types`).

        Raises
        ------
        InputError
            Naming the field (``mounts[0].type``) as the edited file would.
        """
        from mountopt.model.edit import with_types

        return with_types(self, types)

    def with_positions(self, positions: Mapping[str, Sequence[float]]) -> Problem:
        """A new validated problem in which the named mounts stand at new points.

        Parameters
        ----------
        positions : mapping of str to (float, float, float)
            Mount name → ``at`` [m].

        Returns
        -------
        Problem
            The edited copy.

        Raises
        ------
        InputError
            Naming the field (``mounts[0].at[1]``) as the edited file would.
        """
        from mountopt.model.edit import with_positions

        return with_positions(self, positions)

    def with_stiffness_scale(self, factors: Mapping[str, float]) -> Problem:
        """A new validated problem in which the named mounts are stiffer or softer.

        Parameters
        ----------
        factors : mapping of str to float
            Mount name → ``stiffness_scale``, finite and > 0 [-] (1.1: 10 % stiffer).

        Returns
        -------
        Problem
            The edited copy (see :func:`mountopt.model.edit.with_stiffness_scale`).

        Raises
        ------
        InputError
            Naming the field (``mounts[0].stiffness_scale``) as the edited file would.
        """
        from mountopt.model.edit import with_stiffness_scale

        return with_stiffness_scale(self, factors)

    def __eq__(self, other: object) -> bool:
        """Same model: equal data (paths resolved) and equal catalogues."""
        if not isinstance(other, Problem):
            return NotImplemented
        from mountopt.model.edit import same_problem

        return same_problem(self, other)

    def __hash__(self) -> int:
        return hash((self.name, len(self.bodies), len(self.mounts)))


def _times(v: tuple[float, float, float], factor: float) -> tuple[float, float, float]:
    return (v[0] * factor, v[1] * factor, v[2] * factor)


def bind_catalog(problem: Problem, catalog: Catalog, *, file: str, path: Path | None) -> Problem:
    """Check a problem's mount types against its catalogue and attach both.

    This is the one place where a problem meets its catalogue.

    Parameters
    ----------
    problem : Problem
        A validated problem.
    catalog : Catalog
        The types of the problem's catalogues.
    file : str
        The problem file's label, for errors.
    path : pathlib.Path or None
        The problem file, stored as ``problem.path``.

    Returns
    -------
    Problem
        `problem`, now with ``catalog`` and ``path``.

    Raises
    ------
    InputError
        For the first mount whose ``type`` or ``types`` names a type the catalogue lacks.
    """
    for i, mount in enumerate(problem.mounts):
        refs = [] if mount.type is None else [(mount.type, f"mounts[{i}].type")]
        refs += [(t, f"mounts[{i}].types[{k}]") for k, t in enumerate(mount.types or ())]
        for name, field in refs:
            if name in catalog:
                continue
            if not problem.catalogs and len(catalog) == 0:
                message = (
                    f"unknown mount type {show(name)}: the problem lists no catalogues "
                    '(add catalogs = ["..."])'
                )
            else:
                message = UnknownTypeError(name, catalog.names()).message
            raise InputError(file, field, message)
    problem._catalog = catalog
    problem._path = path
    return problem
