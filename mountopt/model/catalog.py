"""Mount catalogues (DESIGN §4): file schema, resolution of parallel types, look-up by name.

A catalogue file lists mount *types*. An elementary type gives its properties; a parallel type
(``parallel = {type = "ES 1x50", count = 3}``) is built of `count` copies of another type acting
side by side, and its properties are derived. After loading, every type is a
:class:`ResolvedMountType` with plain SI floats, reached through a :class:`Catalog`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from itertools import pairwise
from typing import Annotated, Any

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    StrictInt,
    ValidationError,
    field_validator,
    model_validator,
)

from mountopt.model.errors import (
    SHOWN_CHARS,
    FieldValueError,
    InputError,
    UnknownTypeError,
    from_validation_error,
    printable,
    show,
    unknown_name_message,
)
from mountopt.model.fields import (
    STRICT,
    Count,
    Damping3,
    LossFactor3,
    Name,
    PositiveStiffness3,
    RotationalDamping3,
    RotationalStiffness3,
    array_of,
    check_unique,
)
from mountopt.model.units import Dimensionless, Force, Frequency, Length

__all__ = [
    "Catalog",
    "CatalogFile",
    "MountTypeSpec",
    "ParallelSpec",
    "ResolvedMountType",
]

Vector3 = tuple[float, float, float]


def _check_load_range(value: tuple[float, float]) -> tuple[float, float]:
    if not value[0] < value[1]:
        raise ValueError(
            f"lower limit must be below the upper limit (got [{value[0]:g}, {value[1]:g}] N)"
        )
    return value


_NonNegForce = Annotated[Force, Field(ge=0.0)]
LoadRange = Annotated[
    tuple[_NonNegForce, _NonNegForce],
    BeforeValidator(array_of(2)),
    AfterValidator(_check_load_range),
]
"""Allowed static load on the load axis, [lo, hi] with 0 <= lo < hi [N]."""

_CurvePoint = Annotated[tuple[Length, Force], BeforeValidator(array_of(2))]


def _check_curve(points: tuple[tuple[float, float], ...]) -> tuple[tuple[float, float], ...]:
    if points[0] != (0.0, 0.0):
        raise FieldValueError(
            f"the curve must start at [0, 0] (got [{points[0][0]:g}, {points[0][1]:g}])", (0,)
        )
    for i in range(1, len(points)):
        (d0, f0), (d1, f1) = points[i - 1], points[i]
        if not (d1 > d0 and f1 > f0):
            raise FieldValueError(
                "deflection and force must both increase strictly from point to point: "
                f"[{d1:g} m, {f1:g} N] follows [{d0:g} m, {f0:g} N] (a force that falls or "
                "stays level is a degenerate model: snap-through, several equilibria)",
                (i,),
            )
    return points


ForceDeflection = Annotated[
    tuple[_CurvePoint, ...], Field(min_length=2), AfterValidator(_check_curve)
]
"""Static force-deflection curve on the load axis: [deflection m, force N] pairs."""


class ParallelSpec(BaseModel):
    """A type built of `count` copies of another type acting in parallel.

    Attributes
    ----------
    type : str
        The name of the type copied (in any catalogue of the problem).
    count : int
        How many copies, >= 1.
    """

    model_config = STRICT

    type: Name
    count: Count


class FrequencyTableSpec(BaseModel):
    """Stiffness and damping of a type as functions of frequency (rubber is viscoelastic).

    Attributes
    ----------
    frequency_hz : tuple of float
        Frequencies, strictly increasing, ≥ 0, at least two [Hz].
    stiffness : tuple of 3-tuples
        Dynamic stiffness along local x, y, z at each frequency, > 0 [N/m].
    loss_factor : tuple of 3-tuples or None
        Loss factor along local x, y, z at each frequency [-].
    damping : tuple of 3-tuples or None
        Viscous damping along local x, y, z at each frequency [N s/m]. Not with loss_factor.
    """

    model_config = STRICT

    frequency_hz: Annotated[tuple[Frequency, ...], Field(min_length=2)]
    stiffness: tuple[PositiveStiffness3, ...]
    loss_factor: tuple[LossFactor3, ...] | None = None
    damping: tuple[Damping3, ...] | None = None

    @model_validator(mode="after")
    def _check_table(self) -> FrequencyTableSpec:
        f = self.frequency_hz
        if f[0] < 0 or any(b <= a for a, b in pairwise(f)):
            raise FieldValueError(
                "frequencies must be ≥ 0 and increase strictly", ("frequency_hz",)
            )
        for key in ("stiffness", "loss_factor", "damping"):
            rows = getattr(self, key)
            if rows is not None and len(rows) != len(f):
                raise FieldValueError(f"{key} needs one row per frequency ({len(f)})", (key,))
        if self.loss_factor is not None and self.damping is not None:
            raise FieldValueError("give either damping or loss_factor, not both", ("damping",))
        return self


@dataclass(frozen=True)
class FrequencyTable:
    """A resolved frequency table (SI): see :class:`FrequencyTableSpec`."""

    frequency_hz: tuple[float, ...]
    stiffness: tuple[Vector3, ...]
    loss_factor: tuple[Vector3, ...] | None
    damping: tuple[Vector3, ...] | None

    def times(self, n: int) -> FrequencyTable:
        """The table of n such mounts in parallel."""
        return FrequencyTable(
            self.frequency_hz,
            tuple(_times(k, n) for k in self.stiffness),
            self.loss_factor,
            None if self.damping is None else tuple(_times(b, n) for b in self.damping),
        )


ELEMENTARY_FIELDS = (
    "stiffness",
    "damping",
    "loss_factor",
    "rotational_stiffness",
    "rotational_damping",
    "rotational_loss_factor",
    "load_range",
    "force_deflection",
    "dynamic_ratio",
    "shore_a",
    "frequency_table",
)
"""Fields that only an elementary type may give; a parallel type derives them."""


class MountTypeSpec(BaseModel):
    """One ``[[types]]`` entry of a catalogue file, as written.

    Attributes
    ----------
    name : str
        Unique across all catalogues of a problem.
    parallel : ParallelSpec or None
        Set for a type built of copies of another type; then only `price` and `source` may
        be given besides.
    stiffness : tuple of 3 float or None
        Along local x, y, z (local y is the load axis), each > 0 [N/m]. Required for an
        elementary type.
    damping : tuple of 3 float or None
        Viscous damping along local x, y, z [N s/m]. Not together with `loss_factor`.
    loss_factor : tuple of 3 float or None
        Hysteretic loss factor along local x, y, z [-] (one number in the file means the same
        on all three axes).
    rotational_stiffness : tuple of 3 float or None
        About local x, y, z [N m/rad].
    rotational_damping : tuple of 3 float or None
        About local x, y, z [N m s/rad].
    rotational_loss_factor : tuple of 3 float or None
        Loss factor of the rotational stiffness about local x, y, z [-]; absent: the same as
        `loss_factor` axis by axis.
    load_range : tuple of 2 float or None
        Allowed static load on the load axis, 0 <= lo < hi [N].
    force_deflection : tuple of (float, float) or None
        Static curve on the load axis, (deflection [m], force [N]) pairs from (0, 0),
        strictly increasing in both.
    dynamic_ratio : float or None
        Dynamic to static stiffness ratio, >= 1 [-]; 1 if absent.
    shore_a : float or None
        Rubber hardness, 10 to 100 [Shore A].
    frequency_table : FrequencyTableSpec or None
        Stiffness and loss factor (or damping) per local axis over frequency; used in every
        frequency response instead of `stiffness`/`damping` (and for the modes, at each
        mode's own frequency).
    price : float or None
        Price per mount, >= 0 [any currency, consistent within a problem].
    source : str
        Where the numbers come from. Required.
    """

    model_config = STRICT

    name: Name
    parallel: ParallelSpec | None = None
    stiffness: PositiveStiffness3 | None = None
    damping: Damping3 | None = None
    loss_factor: LossFactor3 | None = None
    rotational_stiffness: RotationalStiffness3 | None = None
    rotational_damping: RotationalDamping3 | None = None
    rotational_loss_factor: LossFactor3 | None = None
    load_range: LoadRange | None = None
    force_deflection: ForceDeflection | None = None
    dynamic_ratio: Annotated[Dimensionless, Field(ge=1.0)] | None = None
    shore_a: Annotated[Dimensionless, Field(ge=10.0, le=100.0)] | None = None
    frequency_table: FrequencyTableSpec | None = None
    price: Annotated[Dimensionless, Field(ge=0.0)] | None = None
    source: Name

    @model_validator(mode="after")
    def _check_kind(self) -> MountTypeSpec:
        if self.parallel is not None:
            for key in ELEMENTARY_FIELDS:
                if getattr(self, key) is not None:
                    raise FieldValueError(
                        f"a parallel type takes its {key} from {show(self.parallel.type)}; remove "
                        "it (a parallel type may give only name, parallel, price and source)",
                        (key,),
                    )
            return self
        if self.stiffness is None:
            raise FieldValueError(
                "required key is missing: an elementary type needs stiffness "
                "(or give parallel = {type = ..., count = N})",
                ("stiffness",),
            )
        if self.damping is not None and self.loss_factor is not None:
            raise FieldValueError("give either damping or loss_factor, not both", ("loss_factor",))
        return self


class CatalogFile(BaseModel):
    """A catalogue file, as written (DESIGN §4).

    Attributes
    ----------
    family : str
        The product family, e.g. ``"ES"``.
    schema_version : int
        Version of the file format; only 1 exists.
    types : tuple of MountTypeSpec
        The types, at least one, names unique.
    """

    model_config = STRICT

    family: Name
    schema_version: StrictInt = 1
    types: Annotated[tuple[MountTypeSpec, ...], Field(min_length=1)]

    @field_validator("schema_version")
    @classmethod
    def _check_version(cls, value: int) -> int:
        if value != 1:
            raise ValueError(
                f"this mountopt reads catalogue schema_version 1 only (the file says {value})"
            )
        return value

    @model_validator(mode="after")
    def _check_names(self) -> CatalogFile:
        check_unique(
            [(t.name, ("types", i, "name")) for i, t in enumerate(self.types)], "type name"
        )
        return self


@dataclass(frozen=True, slots=True)
class ResolvedMountType:
    """A mount type with every property flattened to SI floats.

    Attributes
    ----------
    name : str
        The type's name.
    stiffness : tuple of 3 float
        Along local x, y, z; local y is the load axis [N/m].
    damping : tuple of 3 float
        Viscous damping along local x, y, z [N s/m]; zeros if the catalogue gives none.
    loss_factor : tuple of 3 float
        Hysteretic loss factor along local x, y, z [-]; zeros if the catalogue gives none.
    rotational_stiffness : tuple of 3 float
        About local x, y, z [N m/rad]; zeros if absent.
    rotational_damping : tuple of 3 float
        About local x, y, z [N m s/rad]; zeros if absent.
    load_range : tuple of 2 float or None
        Allowed static load on the load axis [N].
    force_deflection : tuple of (float, float) or None
        Static curve on the load axis, (deflection [m], force [N]) pairs.
    dynamic_ratio : float
        Dynamic to static stiffness ratio [-].
    shore_a : float or None
        Rubber hardness [Shore A].
    price : float or None
        Price per mount.
    source : str
        Where the numbers come from.
    family : str
        The catalogue's family.
    catalog_file : str
        The catalogue file the type is defined in.
    parallel_of : tuple of (str, int) or None
        ``(type name, count)`` for a parallel type, else None.
    frequency_table : FrequencyTable or None
        Stiffness and damping over frequency.
    rotational_loss_factor : tuple of 3 float or None
        Loss factor of the rotational stiffness [-]; None: the same as `loss_factor`.
    """

    name: str
    stiffness: Vector3
    damping: Vector3
    loss_factor: Vector3
    rotational_stiffness: Vector3
    rotational_damping: Vector3
    load_range: tuple[float, float] | None
    force_deflection: tuple[tuple[float, float], ...] | None
    dynamic_ratio: float
    shore_a: float | None
    price: float | None
    source: str
    family: str
    catalog_file: str
    parallel_of: tuple[str, int] | None = None
    frequency_table: FrequencyTable | None = None
    rotational_loss_factor: Vector3 | None = None

    @property
    def loss_factor6(self) -> tuple[float, ...]:
        """Loss factors of the translational then rotational stiffness [-]."""
        rotational = self.rotational_loss_factor
        return self.loss_factor + (self.loss_factor if rotational is None else rotational)


_ZERO3: Vector3 = (0.0, 0.0, 0.0)


def _times(v: Vector3, n: int) -> Vector3:
    return (v[0] * n, v[1] * n, v[2] * n)


def _elementary(spec: MountTypeSpec, family: str, file: str) -> ResolvedMountType:
    assert spec.stiffness is not None  # guaranteed by MountTypeSpec._check_kind
    return ResolvedMountType(
        name=spec.name,
        stiffness=spec.stiffness,
        damping=spec.damping or _ZERO3,
        loss_factor=spec.loss_factor or _ZERO3,
        rotational_stiffness=spec.rotational_stiffness or _ZERO3,
        rotational_damping=spec.rotational_damping or _ZERO3,
        rotational_loss_factor=spec.rotational_loss_factor,
        load_range=spec.load_range,
        force_deflection=spec.force_deflection,
        dynamic_ratio=1.0 if spec.dynamic_ratio is None else spec.dynamic_ratio,
        shore_a=spec.shore_a,
        price=spec.price,
        source=spec.source,
        family=family,
        catalog_file=file,
        frequency_table=None
        if spec.frequency_table is None
        else FrequencyTable(
            spec.frequency_table.frequency_hz,
            spec.frequency_table.stiffness,
            spec.frequency_table.loss_factor,
            spec.frequency_table.damping,
        ),
    )


def _parallel(
    spec: MountTypeSpec, base: ResolvedMountType, family: str, file: str
) -> ResolvedMountType:
    assert spec.parallel is not None
    n = spec.parallel.count
    price = spec.price
    if price is None and base.price is not None:
        price = base.price * n
    return ResolvedMountType(
        name=spec.name,
        stiffness=_times(base.stiffness, n),
        damping=_times(base.damping, n),
        loss_factor=base.loss_factor,
        rotational_stiffness=_times(base.rotational_stiffness, n),
        rotational_damping=_times(base.rotational_damping, n),
        rotational_loss_factor=base.rotational_loss_factor,
        load_range=None
        if base.load_range is None
        else (base.load_range[0] * n, base.load_range[1] * n),
        force_deflection=None
        if base.force_deflection is None
        else tuple((d, f * n) for d, f in base.force_deflection),
        dynamic_ratio=base.dynamic_ratio,
        shore_a=base.shore_a,
        price=price,
        source=spec.source,
        family=family,
        catalog_file=file,
        parallel_of=(spec.parallel.type, n),
        frequency_table=None if base.frequency_table is None else base.frequency_table.times(n),
    )


def _finite(value: Any) -> bool:
    """Whether every float in a resolved type (nested tuples, dataclasses) is finite."""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, tuple):
        return all(_finite(v) for v in value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return all(_finite(getattr(value, f.name)) for f in dataclasses.fields(value))
    return True


class Catalog:
    """The mount types available to a problem, from one or several catalogue files.

    Parameters
    ----------
    types : iterable of ResolvedMountType
        The types; names must be unique.

    Raises
    ------
    ValueError
        If two types share a name.

    Examples
    --------
    >>> cat = load_catalogs(["catalogs/es.toml"])  # doctest: +SKIP
    >>> cat.lookup("ES 3x50").stiffness  # doctest: +SKIP
    (800000.0, 1500000.0, 1000000.0)
    """

    def __init__(self, types: Iterable[ResolvedMountType] = ()) -> None:
        self._types: dict[str, ResolvedMountType] = {}
        for t in types:
            if t.name in self._types:
                raise ValueError(
                    f"duplicate mount type {show(t.name)} ({self._types[t.name].catalog_file} "
                    f"and {t.catalog_file})"
                )
            self._types[t.name] = t

    @classmethod
    def from_data(cls, sources: Iterable[tuple[str, Mapping[str, Any]]]) -> Catalog:
        """Validate catalogue data and resolve parallel types across all of it.

        Parameters
        ----------
        sources : iterable of (str, mapping)
            ``(file label, parsed TOML data)`` for each catalogue, in order.

        Returns
        -------
        Catalog
            All types of all sources.

        Raises
        ------
        InputError
            Naming the catalogue (by its label) and the field at fault.
        """
        specs: dict[str, tuple[MountTypeSpec, str, int, str]] = {}
        for label, data in sources:
            try:
                parsed = CatalogFile.model_validate(data)
            except ValidationError as exc:
                raise from_validation_error(exc, label, CatalogFile) from None
            for i, spec in enumerate(parsed.types):
                if spec.name in specs:
                    raise InputError(
                        label,
                        f"types[{i}].name",
                        f"duplicate type name {show(spec.name)}: already defined in "
                        f"{specs[spec.name][1]}",
                    )
                specs[spec.name] = (spec, label, i, parsed.family)

        resolved: dict[str, ResolvedMountType] = {}

        def resolve(name: str, chain: tuple[str, ...]) -> ResolvedMountType:
            if name in resolved:
                return resolved[name]
            spec, label, i, family = specs[name]
            if spec.parallel is None:
                result = _elementary(spec, family, label)
            else:
                ref = spec.parallel.type
                field = f"types[{i}].parallel.type"
                if ref == name:
                    raise InputError(label, field, f"type {show(name)} is built of itself")
                if ref in chain:
                    loop = [*chain[chain.index(ref) :], name, ref]
                    if len(loop) > 8:  # a long cycle: its two ends
                        loop = [*loop[:4], f"({len(loop) - 8} more)", *loop[-4:]]
                    cycle = " -> ".join(printable(n)[:SHOWN_CHARS] for n in loop)
                    raise InputError(label, field, f"parallel types form a cycle: {cycle}")
                if ref not in specs:
                    raise InputError(label, field, unknown_name_message("mount type", ref, specs))
                base = resolve(ref, (*chain, name))
                try:
                    result = _parallel(spec, base, family, label)
                except OverflowError:
                    result = None
                if result is None or not _finite(result):
                    raise InputError(
                        label,
                        f"types[{i}].parallel.count",
                        f"{spec.parallel.count} copies of {show(ref)} give properties too large "
                        "for floating point (not finite)",
                    )
            resolved[name] = result
            return result

        return cls(resolve(name, ()) for name in specs)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], label: str = "<catalog>") -> Catalog:
        """Build a catalogue in code from the data of one catalogue file (DESIGN §4).

        Parameters
        ----------
        data : mapping
            ``{"family": ..., "types": [{"name": ..., "stiffness": [...], "source": ...}]}``
            with the keys of a catalogue file; SI units or unit strings.
        label : str
            How errors name the data.

        Returns
        -------
        Catalog
            Its types; it may stand in a problem's ``catalogs`` list.

        Raises
        ------
        InputError
            Naming `label` and the field at fault.
        """
        return cls.from_data([(label, data)])

    def lookup(self, name: str) -> ResolvedMountType:
        """Return the type called `name`.

        Parameters
        ----------
        name : str
            A type name.

        Returns
        -------
        ResolvedMountType
            The type.

        Raises
        ------
        UnknownTypeError
            A ``KeyError`` whose message lists close matches or the known names.
        """
        try:
            return self._types[name]
        except KeyError:
            raise UnknownTypeError(name, list(self._types)) from None

    __getitem__ = lookup

    def names(self) -> tuple[str, ...]:
        """Return the names of all types, in file order.

        Returns
        -------
        tuple of str
            The names.
        """
        return tuple(self._types)

    @property
    def files(self) -> tuple[str, ...]:
        """The catalogue files the types come from, in order, each once."""
        return tuple(dict.fromkeys(t.catalog_file for t in self._types.values()))

    def __iter__(self) -> Iterator[ResolvedMountType]:
        return iter(self._types.values())

    def __len__(self) -> int:
        return len(self._types)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Catalog):
            return NotImplemented
        return self._types == other._types

    def __hash__(self) -> int:
        return hash(tuple(self._types.values()))

    def __contains__(self, name: object) -> bool:
        return name in self._types

    def __repr__(self) -> str:
        return f"Catalog({len(self)} types from {', '.join(self.files) or 'no files'})"
