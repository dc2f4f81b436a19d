"""Problem file schema (DESIGN §3): bodies, joints, mounts, analysis, excitations, design.

The classes mirror the TOML tables one to one and use the file's key names; the parts
(bodies, joints, mounts, analysis) are in :mod:`mountopt.model.parts` and re-exported here.
After validation every number is a plain float in SI units, every vector a tuple. A
:class:`Problem` checks its own names and references; mount types are checked against the
catalogues by :func:`bind_catalog`, which the loaders in :mod:`mountopt.model.loading`
call. The library API of a problem (``from_dict``, ``to_dict``, ``with_*``) is a separate
block at the end of :class:`Problem`; its work is in :mod:`mountopt.model.edit`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any

from pydantic import (
    BaseModel,
    Field,
    PrivateAttr,
    model_validator,
)

from mountopt.model.catalog import Catalog, ResolvedMountType
from mountopt.model.design import Design
from mountopt.model.edit import scaled_type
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
    Name,
    check_unique,
)
from mountopt.model.parts import (
    _DEFAULT_AXES,
    _ZERO3,
    DOF_NAMES,
    Analysis,
    Body,
    Box,
    Joint,
    Mount,
    Region,
    Vertical,
    default_axes,
)
from mountopt.model.passive import (
    FloorExcitation,
    Location,
    RelativeMotion,
    check_wave_directions,
)
from mountopt.model.tilt import check_tilts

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
    def from_dict(cls, data: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".") -> Problem:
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
