"""Excitation and operation parts of a problem file: ``[[excitations]]`` and ``[[operation]]``.

An excitation is one of three kinds:

- ``force`` (the default): a harmonic force of fixed direction at a point;
- ``unbalance``: a force m·e·Ω² rotating about an ``axis`` at a point (a rotor's unbalance),
  given as ``mass_radius`` m·e [kg m] or as an ISO 1940 balance grade with the rotor mass;
- ``torque``: a harmonic moment about an ``axis`` (an engine's firing torque) [N m].

Each acts at ``order`` × running speed. Its amplitude is constant (``amplitude``), a table over
running speed (``amplitude_table``, PCHIP-interpolated), or, for an unbalance, m·e·Ω².

An operation is a named running-speed range with the orders present in it (idle, rated,
overspeed). The old single ``[operation]`` table is one unnamed operation.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    ValidationError,
    model_validator,
)

from mountopt.model.errors import (
    FieldValueError,
    _describe,
    _most_helpful_first,
    from_validation_error,
)
from mountopt.model.fields import (
    STRICT,
    Direction,
    Name,
    Point,
    array_of,
    check_amplitude_table,
    check_unique,
)
from mountopt.model.units import Dimensionless, Force, Frequency, Mass, quantity

__all__ = [
    "ORDER_TOL",
    "AmplitudeTable",
    "Excitation",
    "Operation",
    "acts_in",
    "balance_grade_value",
    "check_operations",
    "named_operations",
    "operation_orders",
    "validate_operation",
]

ORDER_TOL = 1e-9
"""Two orders closer than this are the same order [-]."""

Torque = Annotated[float, BeforeValidator(quantity("N*m", "moment"))]
MassRadius = Annotated[float, BeforeValidator(quantity("kg*m", "unbalance (mass × radius)"))]
_Speed = Annotated[float, BeforeValidator(quantity("m/s", "balance grade velocity"))]
_PositiveFrequency = Annotated[Frequency, Field(gt=0.0)]
_GRADE = re.compile(r"\s*G\s*([0-9]+(?:\.[0-9]*)?)\s*", re.IGNORECASE)


def balance_grade_value(value: Any) -> Any:
    """Read an ISO 1940 balance grade: ``"G6.3"`` is e·Ω = 6.3 mm/s; a number is in m/s.

    Parameters
    ----------
    value : Any
        ``"G6.3"``, ``"6.3 mm/s"`` or a TOML number [m/s].

    Returns
    -------
    Any
        The value with a ``G`` grade turned into ``"<number> mm/s"``; other values unchanged
        (the unit validator reads them).
    """
    if isinstance(value, str):
        match = _GRADE.fullmatch(value)
        if match is not None:
            return f"{match.group(1)} mm/s"
    return value


_Grade = Annotated[_Speed, BeforeValidator(balance_grade_value), Field(gt=0.0)]


class AmplitudeTable(BaseModel):
    """Amplitude against running speed, PCHIP-interpolated (as the floor spectra are).

    Attributes
    ----------
    speed_hz : tuple of float
        Running speeds, strictly increasing, ≥ 0 [Hz] (``"rpm"`` strings allowed).
    amplitude : tuple of float
        Force [N] or moment [N m] amplitudes at those speeds, finite and ≥ 0.
    """

    model_config = STRICT

    speed_hz: Annotated[tuple[Frequency, ...], Field(min_length=2)]
    amplitude: Annotated[tuple[float, ...], Field(min_length=2)]

    @model_validator(mode="after")
    def _check_table(self) -> AmplitudeTable:
        check_amplitude_table(self.speed_hz, self.amplitude, "speed_hz", "speeds", "speed")
        return self


_KIND_KEYS: dict[str, tuple[str, ...]] = {
    "force": ("direction", "amplitude", "amplitude_table"),
    "unbalance": ("axis", "mass_radius", "balance_grade", "rotor_mass", "service_speed"),
    "torque": ("axis", "amplitude", "amplitude_table"),
}
_OPTIONAL_KEYS = (
    "direction",
    "axis",
    "amplitude",
    "amplitude_table",
    "mass_radius",
    "balance_grade",
    "rotor_mass",
    "service_speed",
)


class Excitation(BaseModel):
    """A harmonic excitation of the machine: a force, a rotating unbalance or a torque.

    Attributes
    ----------
    name : str
        Unique among the excitations.
    kind : {"force", "unbalance", "torque"}
        What acts; ``force`` by default.
    body : str
        The body it acts on.
    at : tuple of 3 float
        Point of application [m] (for a torque, where the moment acts; a moment on a rigid body
        does not depend on it).
    direction : tuple of 3 float or None
        ``force``: unit vector of the force (normalised from the file's non-zero vector) [-].
    axis : tuple of 3 float or None
        ``unbalance``: the rotor's axis of rotation, the force turning about it by the right-
        hand rule; ``torque``: the axis of the moment. Unit vector [-].
    amplitude : float or None
        ``force`` [N] or ``torque`` [N m], > 0: constant amplitude.
    amplitude_table : AmplitudeTable or None
        ``force`` or ``torque``: the amplitude against running speed instead.
    mass_radius : float or None
        ``unbalance``: m·e, the unbalance [kg m], > 0.
    balance_grade : float or None
        ``unbalance``: ISO 1940 grade e·Ω_max instead of ``mass_radius``, ``"G6.3"`` =
        6.3 mm/s [m/s]; needs ``rotor_mass``.
    rotor_mass : float or None
        ``unbalance`` with a grade: the rotor's mass [kg].
    service_speed : float or None
        ``unbalance`` with a grade: the maximum service speed the grade refers to [Hz]; the
        highest speed of the operations if absent.
    order : float
        Harmonic of the running speed it acts at, > 0; its frequency is order × speed [-].
    """

    model_config = STRICT

    name: Name
    kind: Literal["force", "unbalance", "torque"] = "force"
    body: Name
    at: Point
    direction: Direction | None = None
    axis: Direction | None = None
    amplitude: Annotated[Force, Field(gt=0.0)] | None = None
    amplitude_table: AmplitudeTable | None = None
    mass_radius: Annotated[MassRadius, Field(gt=0.0)] | None = None
    balance_grade: _Grade | None = None
    rotor_mass: Annotated[Mass, Field(gt=0.0)] | None = None
    service_speed: _PositiveFrequency | None = None
    order: Annotated[Dimensionless, Field(gt=0.0)] = 1.0

    @model_validator(mode="before")
    @classmethod
    def _torque_amplitude_unit(cls, data: Any) -> Any:
        """A torque's amplitude is a moment [N m]: convert unit strings before validation."""
        if isinstance(data, dict) and data.get("kind") == "torque":
            amplitude = data.get("amplitude")
            if isinstance(amplitude, str):
                try:
                    data = {**data, "amplitude": quantity("N*m", "moment")(amplitude)}
                except ValueError as error:
                    raise FieldValueError(str(error), ("amplitude",)) from None
        return data

    @model_validator(mode="after")
    def _check_kind(self) -> Excitation:
        allowed = _KIND_KEYS[self.kind]
        for key in _OPTIONAL_KEYS:
            if getattr(self, key) is not None and key not in allowed:
                raise FieldValueError(
                    f"{key} does not belong to an excitation of kind {self.kind!r} "
                    f"(it takes {', '.join(allowed)})",
                    (key,),
                )
        if self.kind == "force" and self.direction is None:
            raise FieldValueError(
                "required key is missing: a force needs a direction", ("direction",)
            )
        if self.kind in ("unbalance", "torque") and self.axis is None:
            raise FieldValueError(
                f"required key is missing: a {self.kind} needs an axis", ("axis",)
            )
        if self.kind in ("force", "torque"):
            if (self.amplitude is None) == (self.amplitude_table is None):
                raise FieldValueError(
                    "give exactly one of amplitude and amplitude_table", ("amplitude",)
                )
        else:
            self._check_unbalance()
        return self

    def _check_unbalance(self) -> None:
        if (self.mass_radius is None) == (self.balance_grade is None):
            raise FieldValueError(
                "an unbalance needs exactly one of mass_radius [kg m] or balance_grade "
                "(with rotor_mass)",
                ("mass_radius",),
            )
        if self.balance_grade is not None and self.rotor_mass is None:
            raise FieldValueError("balance_grade needs rotor_mass [kg]", ("rotor_mass",))
        for key in ("rotor_mass", "service_speed"):
            if getattr(self, key) is not None and self.balance_grade is None:
                raise FieldValueError(f"{key} goes with balance_grade", (key,))

    @property
    def speed_dependent(self) -> bool:
        """True when the response must be read against running speed: an unbalance, an
        amplitude table, or an order other than 1."""
        return (
            self.kind == "unbalance"
            or self.amplitude_table is not None
            or abs(self.order - 1.0) > ORDER_TOL
        )

    def unbalance(self, top_speed_hz: float | None) -> float:
        """The unbalance m·e of an ``unbalance`` excitation [kg m].

        Parameters
        ----------
        top_speed_hz : float or None
            Highest running speed of the operations [Hz], used for a balance grade without
            ``service_speed``.

        Returns
        -------
        float
            ``mass_radius``, or rotor_mass · G / Ω_max for a grade (ISO 1940: e = G / Ω).

        Raises
        ------
        ValueError
            For a grade without service speed when no operation gives one.
        """
        if self.mass_radius is not None:
            return float(self.mass_radius)
        assert self.balance_grade is not None and self.rotor_mass is not None
        speed = self.service_speed if self.service_speed is not None else top_speed_hz
        if speed is None:
            raise ValueError("balance_grade needs service_speed or an [operation] speed_range")
        return float(self.rotor_mass * self.balance_grade / (2.0 * math.pi * speed))


def _check_speed_range(value: tuple[float, float]) -> tuple[float, float]:
    if value[0] > value[1]:
        raise ValueError(f"speed_range must be [lo, hi] with lo <= hi (got {list(value)} Hz)")
    return value


class Operation(BaseModel):
    """A running-speed range of the machine.

    Attributes
    ----------
    name : str or None
        Unique among the operations (``idle``, ``rated``); required in ``[[operation]]``
        lists, ``"operation"`` for the single ``[operation]`` table.
    speed_range : tuple of 2 float
        Running speeds, 0 < lo <= hi [Hz] (``"rpm"`` strings allowed).
    orders : tuple of float or None
        Orders of the running speed present in this range, each > 0, unique; if absent, the
        orders of all excitations (1 when there are none).
    """

    model_config = STRICT

    name: Name | None = None
    speed_range: Annotated[
        tuple[_PositiveFrequency, _PositiveFrequency],
        BeforeValidator(array_of(2)),
        AfterValidator(_check_speed_range),
    ]
    orders: (
        Annotated[tuple[Annotated[Dimensionless, Field(gt=0.0)], ...], Field(min_length=1)] | None
    ) = None

    @model_validator(mode="after")
    def _check(self) -> Operation:
        for i, a in enumerate(self.orders or ()):
            for b in (self.orders or ())[:i]:
                if abs(a - b) <= ORDER_TOL:
                    raise FieldValueError(f"order {a:g} is listed twice", ("orders", i))
        return self


def validate_operation(value: Any) -> Any:
    """Validate ``operation``: one table (``[operation]``) or a list (``[[operation]]``).

    The two forms are validated here, before the problem's own fields, so that an error names
    the field as the file writes it (``operation.speed_range`` or
    ``operation[1].speed_range``) rather than the branch of a union.

    Parameters
    ----------
    value : Any
        The file's ``operation`` value.

    Returns
    -------
    Operation or tuple of Operation
        The validated form; anything else unchanged (the field validator reports it).

    Raises
    ------
    FieldValueError
        For the first invalid entry, located below ``operation``.
    """
    if isinstance(value, list | tuple):
        if not value:
            raise FieldValueError("must have at least 1 entry")
        return tuple(_one_operation(item, (i,)) for i, item in enumerate(value))
    if isinstance(value, dict):
        return _one_operation(value, ())
    if value is None:
        return value
    # A string or number: said here, since pydantic's union error would name its own
    # validators ("function-after[...]") in the field path (found by the fuzz run).
    raise FieldValueError(f"expected a table or an array of tables, got {_describe(value)}")


def _one_operation(item: Any, prefix: tuple[int, ...]) -> Operation:
    if isinstance(item, Operation):
        return item
    if not isinstance(item, dict):
        raise FieldValueError("expected a table", prefix)
    try:
        return Operation.model_validate(item)
    except ValidationError as exc:
        first = _most_helpful_first(exc.errors())[0]
        loc = tuple(first["loc"])
        error = first.get("ctx", {}).get("error")
        if isinstance(error, FieldValueError):
            loc = loc + error.loc
        message = from_validation_error(exc, "", Operation).message
        message = message.split(" (and ", 1)[0] if "more problem" in message else message
        raise FieldValueError(message, prefix + loc) from None


def named_operations(operation: Operation | tuple[Operation, ...] | None) -> tuple[Operation, ...]:
    """The operating ranges as a list, each named (``"operation"`` for a single table).

    Parameters
    ----------
    operation : Operation or tuple of Operation or None
        A problem's ``operation`` as written.
    """
    if operation is None:
        return ()
    if isinstance(operation, Operation):
        if operation.name is not None:
            return (operation,)
        return (operation.model_copy(update={"name": "operation"}),)
    return operation


def acts_in(excitation: Excitation, operation: Operation) -> bool:
    """Whether an excitation is present in an operation.

    It is when its order is among the operation's ``orders`` (to :data:`ORDER_TOL`), or when
    the operation lists no orders.
    """
    if operation.orders is None:
        return True
    return any(abs(excitation.order - k) <= ORDER_TOL for k in operation.orders)


def operation_orders(
    operation: Operation, excitations: tuple[Excitation, ...]
) -> tuple[float, ...]:
    """Orders present in an operation, ascending and unique.

    Its ``orders``; else the orders of the excitations; 1 when there are none.
    """
    if operation.orders is not None:
        return tuple(sorted(operation.orders))
    orders: list[float] = []
    for e in excitations:
        if not any(abs(e.order - k) <= ORDER_TOL for k in orders):
            orders.append(float(e.order))
    return tuple(sorted(orders)) or (1.0,)


def check_operations(
    operation: Operation | tuple[Operation, ...] | None, excitations: tuple[Excitation, ...]
) -> None:
    """Operation names, and every excitation against the operations.

    Each ``[[operation]]`` entry is named, uniquely; every excitation acts in at least one
    operation (when there are operations); an amplitude table covers the speeds of every
    operation the excitation acts in; a balance grade has a service speed.

    Raises
    ------
    FieldValueError
        Located from the problem's root.
    """
    if isinstance(operation, tuple):
        for i, op in enumerate(operation):
            if op.name is None:
                raise FieldValueError(
                    "required key is missing: each [[operation]] entry needs a name",
                    ("operation", i, "name"),
                )
        check_unique(
            [(op.name or "", ("operation", i, "name")) for i, op in enumerate(operation)],
            "operation name",
        )
    operations = named_operations(operation)
    for i, e in enumerate(excitations):
        acting = [op for op in operations if acts_in(e, op)]
        if operations and not acting:
            listed = "; ".join(
                f"{op.name}: " + ", ".join(f"{k:g}" for k in operation_orders(op, excitations))
                for op in operations
            )
            raise FieldValueError(
                f"order {e.order:g} is in no operation's orders ({listed})",
                ("excitations", i, "order"),
            )
        if e.balance_grade is not None and e.service_speed is None and not operations:
            raise FieldValueError(
                "balance_grade needs service_speed [Hz] when there is no [operation]",
                ("excitations", i, "service_speed"),
            )
        table = e.amplitude_table
        for op in acting if table is not None else ():
            lo, hi = op.speed_range
            if lo < table.speed_hz[0] or hi > table.speed_hz[-1]:
                raise FieldValueError(
                    f"the table covers {table.speed_hz[0]:g}–{table.speed_hz[-1]:g} Hz but "
                    f"operation {op.name!r} runs at {lo:g}–{hi:g} Hz",
                    ("excitations", i, "amplitude_table", "speed_hz"),
                )
