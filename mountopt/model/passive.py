"""Passive-isolation parts of a problem file: floor excitations, locations, relative motion."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, Field, model_validator

from mountopt.model.errors import FieldValueError
from mountopt.model.fields import STRICT, Direction, Name, Point, array_of, check_amplitude_table
from mountopt.model.units import Acceleration, Frequency, Length, Velocity

__all__ = [
    "FloorExcitation",
    "FloorSpectrum",
    "Location",
    "RelativeMotion",
    "check_wave_directions",
]

HORIZONTAL_ATOL = 1e-9  # a unit wave direction's vertical component must be below this

_NamePair = Annotated[tuple[Name, Name], BeforeValidator(array_of(2))]

_Quantity = Literal["displacement", "velocity", "acceleration"]


class FloorSpectrum(BaseModel):
    """A floor-motion amplitude spectrum given in the problem file.

    Attributes
    ----------
    quantity : {"displacement", "velocity", "acceleration"}
        What ``amplitude`` measures.
    frequency_hz : tuple of float
        Frequencies, strictly increasing, ≥ 0 [Hz].
    amplitude : tuple of float
        Amplitudes at those frequencies, ≥ 0 [m, m/s or m/s²].
    """

    model_config = STRICT

    quantity: _Quantity
    frequency_hz: Annotated[tuple[Frequency, ...], Field(min_length=2)]
    amplitude: Annotated[tuple[float, ...], Field(min_length=2)]

    @model_validator(mode="after")
    def _check_table(self) -> FloorSpectrum:
        check_amplitude_table(
            self.frequency_hz, self.amplitude, "frequency_hz", "frequencies", "frequency"
        )
        return self


class FloorExcitation(BaseModel):
    """Harmonic motion of the floor under the mounts (passive isolation).

    Give exactly one of ``displacement``, ``velocity``, ``acceleration`` (an amplitude constant
    over frequency), ``spectrum`` (a table) or ``spectrum_file`` (a CSV file of two columns,
    frequency [Hz] and amplitude, with ``quantity`` saying what the amplitude is).

    Attributes
    ----------
    name : str
        Unique among the floor excitations.
    direction : tuple of 3 float
        Direction of the floor motion, normalised [-].
    displacement, velocity, acceleration : float or None
        Constant amplitude [m], [m/s], [m/s²].
    spectrum : FloorSpectrum or None
        Amplitude table.
    spectrum_file : str or None
        CSV file relative to the problem file.
    quantity : {"displacement", "velocity", "acceleration"} or None
        Quantity of the ``spectrum_file`` amplitudes.
    wave_speed : float or None
        Speed of a travelling floor wave [m/s]: mount s then moves with the phase lag
        Ω (P_s · wave_direction) / wave_speed. None: the floor moves as one.
    wave_direction : tuple of 3 float or None
        Direction the wave travels in along the floor, normalised [-]; it must be horizontal
        (checked against the problem's vertical by :func:`check_wave_directions`).
    """

    model_config = STRICT

    name: Name
    direction: Direction
    displacement: Annotated[Length, Field(gt=0.0)] | None = None
    velocity: Annotated[Velocity, Field(gt=0.0)] | None = None
    acceleration: Annotated[Acceleration, Field(gt=0.0)] | None = None
    spectrum: FloorSpectrum | None = None
    spectrum_file: Name | None = None
    quantity: _Quantity | None = None
    wave_speed: Annotated[Velocity, Field(gt=0.0)] | None = None
    wave_direction: Direction | None = None

    @model_validator(mode="after")
    def _check_form(self) -> FloorExcitation:
        given = [
            k
            for k in ("displacement", "velocity", "acceleration", "spectrum", "spectrum_file")
            if getattr(self, k) is not None
        ]
        if len(given) != 1:
            raise FieldValueError(
                "give exactly one of displacement, velocity, acceleration, spectrum or "
                f"spectrum_file (got {', '.join(given) or 'none'})"
            )
        if (self.spectrum_file is None) != (self.quantity is None):
            raise FieldValueError("spectrum_file and quantity go together", ("quantity",))
        if (self.wave_speed is None) != (self.wave_direction is None):
            raise FieldValueError("wave_speed and wave_direction go together", ("wave_speed",))
        return self


class Location(BaseModel):
    """A named point of the machine whose motion is reported (e.g. the cutting point).

    Attributes
    ----------
    name : str
        Unique among the locations.
    body : str
        The body it belongs to.
    at : tuple of 3 float
        The point [m].
    """

    model_config = STRICT

    name: Name
    body: Name
    at: Point


class RelativeMotion(BaseModel):
    """Relative motion between two locations (tool against workpiece).

    Attributes
    ----------
    name : str
        Unique among the relative motions.
    between : tuple of 2 str
        The two location names; the motion is u(first) − u(second).
    """

    model_config = STRICT

    name: Name
    between: _NamePair


def check_wave_directions(excitations: tuple[FloorExcitation, ...], vertical: str) -> None:
    """Refuse a travelling wave whose direction is not horizontal.

    A floor wave travels along the floor; a vertical component in ``wave_direction`` would
    change every mount's delay (P_s · n)/c by a term in the mount heights that has no physical
    meaning, so it is an input error, not silently used or projected away.

    Parameters
    ----------
    excitations : tuple of FloorExcitation
        The problem's floor excitations (directions already normalised).
    vertical : {"x", "y", "z"}
        The problem's vertical axis.

    Raises
    ------
    FieldValueError
        At ``floor_excitations[i].wave_direction``.
    """
    axis = "xyz".index(vertical)
    for i, e in enumerate(excitations):
        if e.wave_direction is not None and abs(e.wave_direction[axis]) > HORIZONTAL_ATOL:
            raise FieldValueError(
                f"a floor wave travels along the floor: wave_direction must be horizontal, but "
                f"its vertical ({vertical}) component is {e.wave_direction[axis]:.4g} of its "
                f"length; set the {vertical} entry to 0",
                ("floor_excitations", i, "wave_direction"),
            )
