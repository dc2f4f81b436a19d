"""Reading (and writing) measured data: universal files (dataset 58) and CSV.

Formats (``docs/measured-data.md`` is the user's description):

- **UFF dataset 58** (function at nodal DOF), read with ``pyuff``: one dataset per channel.
  The response entity name (record 6, field 5) is the mount name (else the response node
  number is used); the response direction (±1, ±2, ±3) is the global axis (a negative
  direction flips the sign). The ordinate units label (record 9) and denominator label
  (record 10) give the unit, e.g. ``m`` and ``N`` for receptance (without labels: SI by the
  specific data type: 8 displacement m, 11 velocity m/s, 12 acceleration m/s², 13 force N).
  Complex data give magnitude and phase, real data magnitude only.
- **FRF CSV**: ``#`` comment lines; a header ``frequency [Hz], M1.y magnitude [m/N],
  M1.y phase [deg], ...``; then one row per frequency.
- **Peaks CSV**: header ``mount, axis, peak frequency [Hz], peak amplitude [UNIT]``
  (``axis`` optional), one row per channel.
"""

from __future__ import annotations

import csv
import math
import os
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .data import (
    AXES,
    QUANTITIES,
    MeasuredData,
    MeasuredDataError,
    MeasuredFRF,
    MeasuredPeak,
    unit_quantity,
)

__all__ = ["read_csv", "read_measured", "read_uff58", "write_frf_csv", "write_uff58"]

_FREQUENCY = re.compile(r"^frequency\s*\[\s*hz\s*\]$", re.IGNORECASE)
_CHANNEL = re.compile(
    r"^(?P<channel>.+)\.(?P<axis>[xyz])\s+(?P<kind>magnitude|phase)\s*\[(?P<unit>[^\]]+)\]$",
    re.IGNORECASE,
)
_PEAK_FREQUENCY = re.compile(r"^peak\s+frequency\s*\[\s*hz\s*\]$", re.IGNORECASE)
_PEAK_AMPLITUDE = re.compile(r"^peak\s+amplitude\s*\[(?P<unit>[^\]]+)\]$", re.IGNORECASE)

# UFF specific data types → SI unit (record 8–10, field 1).
_UFF_SPECIFIC = {8: "m", 11: "m/s", 12: "m/s^2", 13: "N"}
_UFF_FUNCTIONS = {0: "general", 4: "frequency response function", 12: "spectrum"}
_UFF_NUMERATOR = {"displacement": 8, "receptance": 8, "mobility": 11, "accelerance": 12}


def read_measured(path: str | os.PathLike[str]) -> MeasuredData:
    """Read a measured data file, by its extension.

    ``.uff``, ``.unv`` and ``.uf`` are universal files (:func:`read_uff58`); ``.csv`` and
    ``.txt`` are CSV (:func:`read_csv`).

    Raises
    ------
    MeasuredDataError
        When the file is missing, of an unknown kind or unusable.
    """
    suffix = Path(path).suffix.lower()
    if suffix in (".uff", ".unv", ".uf"):
        return read_uff58(path)
    if suffix in (".csv", ".txt"):
        return read_csv(path)
    raise MeasuredDataError(
        str(path),
        "",
        f"unknown kind of measured data file {suffix or '(no extension)'!r}: "
        "expected .uff/.unv (universal file, dataset 58) or .csv",
    )


# ---------------------------------------------------------------------------------------- CSV


def _bounded_bytes(name: str, limit: int) -> bytes:
    """A regular file's bytes under a size cap (no FIFO, no device), or the error naming it."""
    from ..model.errors import InputError
    from ..model.loading import read_regular_file

    try:
        return read_regular_file(name, limit)
    except InputError as err:
        raise MeasuredDataError(name, err.field, err.message) from None


def _lines(path: str | os.PathLike[str]) -> list[tuple[int, str]]:
    from ..model.loading import MAX_TABLE_BYTES

    name = str(path)
    try:
        text = _bounded_bytes(name, MAX_TABLE_BYTES).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MeasuredDataError(name, "", "not a UTF-8 text file") from None
    return [
        (n, line)
        for n, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]


def _delimiter(header: str) -> str:
    for candidate in (",", ";", "\t"):
        if candidate in header:
            return candidate
    return ","


def _number(name: str, line: int, column: str, cell: str) -> float:
    try:
        value = float(cell)
    except ValueError:
        what = "empty" if not cell else f"not a number: {cell!r}"
        if "," in cell:
            what += " (write the decimal separator as '.')"
        raise MeasuredDataError(name, f"line {line}, column {column!r}", what) from None
    if not math.isfinite(value):
        raise MeasuredDataError(name, f"line {line}, column {column!r}", f"not finite: {cell!r}")
    return value


def _rows(path, lines):
    header_line, header_text = lines[0]
    delimiter = _delimiter(header_text)
    header = [h.strip() for h in next(csv.reader([header_text], delimiter=delimiter))]
    rows = []
    for n, text in lines[1:]:
        cells = [c.strip() for c in next(csv.reader([text], delimiter=delimiter))]
        if len(cells) != len(header):
            raise MeasuredDataError(
                str(path), f"line {n}", f"expected {len(header)} values, got {len(cells)}"
            )
        rows.append((n, cells))
    return header_line, header, rows


def read_csv(path: str | os.PathLike[str]) -> MeasuredData:
    """Read measured FRFs or measured peaks from a CSV file.

    The first line that is not blank and not a ``#`` comment is the header; the delimiter is
    the first of ``,``, ``;``, tab found in it; numbers use ``.`` as decimal separator.

    *FRF file*: the first column is ``frequency [Hz]`` (strictly increasing, ≥ 0, at least
    three rows); every other column is ``<mount>.<axis> magnitude [<unit>]`` or
    ``<mount>.<axis> phase [deg]`` (or ``[rad]``); a phase column is optional. Units of the
    magnitude: a displacement (``m``, ``mm``, ``um``), receptance (``m/N``, ``mm/N``),
    mobility (``m/s/N``) or accelerance (``m/s^2/N``).

    *Peaks file*: columns ``mount``, optionally ``axis`` (``x``, ``y``, ``z``; empty or
    absent: the problem's vertical axis), ``peak frequency [Hz]`` and/or
    ``peak amplitude [<unit>]`` (a displacement or receptance unit); an empty cell means not
    measured.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    MeasuredData
        FRFs (format ``csv-frf``) or peaks (``csv-peaks``), values in SI.

    Raises
    ------
    MeasuredDataError
        Naming the file, the line and the column at fault.
    """
    name = str(path)
    lines = _lines(path)
    if not lines:
        raise MeasuredDataError(name, "", "no header line (the file is empty or all comments)")
    header_line, header, rows = _rows(path, lines)
    lowered = [h.lower() for h in header]
    if "mount" in lowered:
        return _read_peaks(name, header_line, header, rows)
    if header and _FREQUENCY.match(header[0]):
        return _read_frf(name, header_line, header, rows)
    raise MeasuredDataError(
        name,
        f"line {header_line}",
        f"unrecognised header {header_text_of(header)!r}: an FRF file starts with "
        "'frequency [Hz]', a peaks file has a 'mount' column",
    )


def header_text_of(header: Sequence[str]) -> str:
    """The header cells joined back for a message."""
    return ", ".join(header)


def _read_frf(name, header_line, header, rows) -> MeasuredData:
    where = f"line {header_line}"
    channels: dict[tuple[str, str], dict[str, tuple[int, str]]] = {}
    for j, column in enumerate(header[1:], start=1):
        match = _CHANNEL.match(column)
        if match is None:
            raise MeasuredDataError(
                name,
                f"{where}, column {column!r}",
                "expected '<mount>.<axis> magnitude [<unit>]' or '<mount>.<axis> phase [deg]'",
            )
        key = (match["channel"].strip(), match["axis"].lower())
        kind = match["kind"].lower()
        entry = channels.setdefault(key, {})
        if kind in entry:
            raise MeasuredDataError(name, f"{where}, column {column!r}", f"second {kind} column")
        entry[kind] = (j, match["unit"].strip())
    if len(rows) < 3:
        raise MeasuredDataError(name, "", f"needs at least 3 rows of data, got {len(rows)}")
    table = np.array(
        [[_number(name, n, header[j], cell) for j, cell in enumerate(cells)] for n, cells in rows]
    )
    freq = table[:, 0]
    for k, (n, _) in enumerate(rows):
        if freq[k] < 0.0:
            raise MeasuredDataError(name, f"line {n}, column {header[0]!r}", "negative frequency")
        if k and freq[k] <= freq[k - 1]:
            raise MeasuredDataError(
                name, f"line {n}, column {header[0]!r}", "frequencies must increase strictly"
            )
    frfs = []
    for (channel, axis), entry in channels.items():
        if "magnitude" not in entry:
            raise MeasuredDataError(
                name, f"{where}, column {header[entry['phase'][0]]!r}", "phase without magnitude"
            )
        j, unit = entry["magnitude"]
        try:
            quantity, factor = unit_quantity(unit)
        except ValueError as err:
            raise MeasuredDataError(name, f"{where}, column {header[j]!r}", str(err)) from None
        magnitude = table[:, j] * factor
        negative = np.flatnonzero(magnitude < 0.0)
        if negative.size:
            raise MeasuredDataError(
                name, f"line {rows[negative[0]][0]}, column {header[j]!r}", "negative magnitude"
            )
        phase = None
        if "phase" in entry:
            jp, phase_unit = entry["phase"]
            if phase_unit.lower() in ("deg", "degree", "degrees", "°"):
                phase = table[:, jp].copy()
            elif phase_unit.lower() in ("rad", "radian", "radians"):
                phase = np.rad2deg(table[:, jp])
            else:
                raise MeasuredDataError(
                    name, f"{where}, column {header[jp]!r}", "phase unit must be deg or rad"
                )
        frfs.append(MeasuredFRF(channel, axis, freq.copy(), magnitude, phase, quantity, unit, name))
    if not frfs:
        raise MeasuredDataError(name, where, "no channel columns after 'frequency [Hz]'")
    return MeasuredData(name, "csv-frf", frfs=tuple(frfs))


def _read_peaks(name, header_line, header, rows) -> MeasuredData:
    where = f"line {header_line}"
    columns: dict[str, int] = {}
    amplitude_unit = None
    for j, column in enumerate(header):
        low = column.lower()
        if low in ("mount", "axis"):
            kind = low
        elif _PEAK_FREQUENCY.match(column):
            kind = "frequency"
        elif (match := _PEAK_AMPLITUDE.match(column)) is not None:
            kind, amplitude_unit = "amplitude", match["unit"].strip()
        else:
            raise MeasuredDataError(
                name,
                f"{where}, column {column!r}",
                "unknown column of a peaks file (allowed: mount, axis, peak frequency [Hz], "
                "peak amplitude [<unit>])",
            )
        if kind in columns:
            raise MeasuredDataError(name, f"{where}, column {column!r}", "duplicate column")
        columns[kind] = j
    if "frequency" not in columns and "amplitude" not in columns:
        raise MeasuredDataError(
            name, where, "a peaks file needs 'peak frequency [Hz]' or 'peak amplitude [<unit>]'"
        )
    quantity, factor = "displacement", 1.0
    if amplitude_unit is not None:
        column = header[columns["amplitude"]]
        try:
            quantity, factor = unit_quantity(amplitude_unit)
        except ValueError as err:
            raise MeasuredDataError(name, f"{where}, column {column!r}", str(err)) from None
        if quantity not in ("displacement", "receptance"):
            raise MeasuredDataError(
                name,
                f"{where}, column {column!r}",
                f"peak amplitudes must be a displacement or receptance, not {quantity}",
            )
    if not rows:
        raise MeasuredDataError(name, "", "no data rows")
    peaks = []
    seen: dict[tuple[str, str | None], int] = {}
    for n, cells in rows:
        mount = cells[columns["mount"]]
        if not mount:
            raise MeasuredDataError(name, f"line {n}, column 'mount'", "empty mount name")
        axis = cells[columns["axis"]].lower() if "axis" in columns else ""
        if axis and axis not in AXES:
            raise MeasuredDataError(
                name, f"line {n}, column {header[columns['axis']]!r}", "axis must be x, y or z"
            )
        values: dict[str, float | None] = {}
        for kind in ("frequency", "amplitude"):
            if kind not in columns or not cells[columns[kind]]:
                values[kind] = None
                continue
            column = header[columns[kind]]
            value = _number(name, n, column, cells[columns[kind]])
            if value <= 0.0:
                raise MeasuredDataError(name, f"line {n}, column {column!r}", "must be positive")
            values[kind] = value
        if values["frequency"] is None and values["amplitude"] is None:
            raise MeasuredDataError(name, f"line {n}", "neither a peak frequency nor an amplitude")
        key = (mount, axis or None)
        if key in seen:
            raise MeasuredDataError(
                name,
                f"line {n}",
                f"channel {mount}.{axis or '(vertical)'} again (line {seen[key]})",
            )
        seen[key] = n
        amplitude = None if values["amplitude"] is None else values["amplitude"] * factor
        peaks.append(
            MeasuredPeak(
                mount,
                axis or None,
                values["frequency"],
                amplitude,
                quantity,
                amplitude_unit or "",
                False,
                f"{name}: line {n}",
            )
        )
    return MeasuredData(name, "csv-peaks", peaks=tuple(peaks))


def write_frf_csv(
    path: str | os.PathLike[str], frfs: Sequence[MeasuredFRF], comment: str = ""
) -> Path:
    """Write FRFs on one common frequency grid as an FRF CSV file (atomically).

    Magnitudes are written in the SI unit of their quantity (``m``, ``m/N``, ...).

    Parameters
    ----------
    path : path-like
        Output file.
    frfs : sequence of MeasuredFRF
        Channels sharing one ``frequency_hz``.
    comment : str
        Text for ``#`` lines at the top.
    """
    from ..report.atomic import write_text_atomic

    freq = frfs[0].frequency_hz
    if any(not np.array_equal(f.frequency_hz, freq) for f in frfs):
        raise ValueError("all channels of an FRF CSV file share one frequency grid")
    header = ["frequency [Hz]"]
    columns = [freq]
    for f in frfs:
        unit = QUANTITIES[f.quantity]
        header.append(f"{f.channel}.{f.axis} magnitude [{unit}]")
        columns.append(f.magnitude)
        if f.phase_deg is not None:
            header.append(f"{f.channel}.{f.axis} phase [deg]")
            columns.append(f.phase_deg)
    lines = [f"# {line}" for line in comment.splitlines()]
    lines.append(",".join(header))
    data = np.column_stack(columns)
    lines += [",".join(f"{v:.12g}" for v in row) for row in data]
    return write_text_atomic(path, "\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------- UFF


def _label(value) -> str:
    text = str(value or "").strip()
    return "" if text.upper() == "NONE" else text


def read_uff58(path: str | os.PathLike[str]) -> MeasuredData:
    """Read measured FRFs from a universal file, datasets of type 58.

    Other dataset types in the file are skipped. See the module docstring for how channels,
    axes and units are taken from the records.

    Parameters
    ----------
    path : path-like
        The universal file (ASCII or binary dataset 58).

    Returns
    -------
    MeasuredData
        One :class:`MeasuredFRF` per dataset 58, values in SI.

    Raises
    ------
    MeasuredDataError
        Naming the file and the dataset at fault.
    """
    import pyuff

    from ..model.loading import MAX_FILE_BYTES

    name = str(path)
    raw = _bounded_bytes(name, MAX_FILE_BYTES)
    delimited = re.search(rb"(?m)^\s*-1\s*$", raw) is not None  # a universal file at all
    if delimited and raw.rstrip().rsplit(b"\n", 1)[-1].strip() != b"-1":
        raise MeasuredDataError(
            name,
            "end of file",
            "truncated: a universal file ends with the delimiter line '-1' after its last "
            "dataset; the last dataset is incomplete",
        )
    try:
        sets = pyuff.UFF(name).read_sets()
    except Exception as err:  # pyuff raises bare Exceptions on malformed files
        raise MeasuredDataError(name, "", f"cannot read as a universal file: {err}") from None
    if isinstance(sets, dict):
        sets = [sets]
    frfs = []
    seen: dict[tuple[str, str], str] = {}
    for k, dataset in enumerate(sets, start=1):
        if dataset.get("type") != 58:
            continue
        where = f"dataset {k} (type 58)"
        frf = _uff_channel(name, where, dataset)
        if frf.key in seen:
            raise MeasuredDataError(
                name, where, f"channel {frf.channel}.{frf.axis} again (first in {seen[frf.key]})"
            )
        seen[frf.key] = where
        frfs.append(frf)
    if not frfs:
        raise MeasuredDataError(name, "", "no dataset 58 (function at nodal DOF) in the file")
    return MeasuredData(name, "uff58", frfs=tuple(frfs))


def _uff_channel(name: str, where: str, ds: dict) -> MeasuredFRF:
    func = int(ds.get("func_type", 0))
    if func not in _UFF_FUNCTIONS:
        raise MeasuredDataError(
            name, where, f"function type {func} is not a frequency response or a spectrum"
        )
    abscissa = int(ds.get("abscissa_spec_data_type", 0))
    x_unit = _label(ds.get("abscissa_axis_units_lab"))
    if abscissa not in (0, 18) or (x_unit and x_unit.lower() != "hz"):
        raise MeasuredDataError(
            name, where, f"abscissa must be frequency in Hz (type {abscissa}, unit {x_unit!r})"
        )
    channel = _label(ds.get("rsp_ent_name")) or str(ds.get("rsp_node", ""))
    direction = int(ds.get("rsp_dir", 0))
    if abs(direction) not in (1, 2, 3):
        raise MeasuredDataError(
            name, where, f"response direction {direction}: only translations ±1, ±2, ±3"
        )
    numerator = _label(ds.get("ordinate_axis_units_lab")) or _UFF_SPECIFIC.get(
        int(ds.get("ordinate_spec_data_type", 0)), ""
    )
    if not numerator:
        raise MeasuredDataError(
            name, where, "unknown ordinate unit: give the ordinate units label (record 9)"
        )
    denominator = _label(ds.get("orddenom_axis_units_lab")) or _UFF_SPECIFIC.get(
        int(ds.get("orddenom_spec_data_type", 0)), ""
    )
    unit = f"({numerator})/({denominator})" if denominator else numerator
    try:
        quantity, factor = unit_quantity(unit)
    except ValueError as err:
        raise MeasuredDataError(name, where, str(err)) from None
    freq = np.asarray(ds.get("x"), dtype=float)
    data = np.asarray(ds.get("data"))
    declared = ds.get("num_pts")
    if declared is not None and (int(declared) != len(freq) or int(declared) != data.size):
        raise MeasuredDataError(
            name,
            where,
            f"incomplete: record 7 declares {int(declared)} points, the data hold "
            f"{min(len(freq), data.size)} (a truncated file?)",
        )
    if freq.ndim != 1 or freq.shape != data.shape or len(freq) < 3:
        raise MeasuredDataError(name, where, "needs at least 3 (frequency, value) pairs")
    if freq[0] < 0.0 or np.any(np.diff(freq) <= 0.0) or not np.all(np.isfinite(freq)):
        raise MeasuredDataError(name, where, "frequencies must be ≥ 0 and increase strictly")
    if not np.all(np.isfinite(data)):
        raise MeasuredDataError(name, where, "data holds NaN or infinite values")
    sign = -1.0 if direction < 0 else 1.0
    if np.iscomplexobj(data):
        values = sign * data * factor
        magnitude, phase = np.abs(values), np.angle(values, deg=True)
    else:
        magnitude, phase = np.abs(data) * factor, None
    shown = f"{numerator}/{denominator}" if denominator else numerator
    return MeasuredFRF(
        channel,
        AXES[abs(direction) - 1],
        freq,
        magnitude,
        phase,
        quantity,
        shown,
        f"{name}: {where}",
    )


def write_uff58(
    path: str | os.PathLike[str], frfs: Sequence[MeasuredFRF], description: str = ""
) -> Path:
    """Write FRFs as an ASCII universal file, one dataset 58 per channel (atomically).

    Parameters
    ----------
    path : path-like
        Output file.
    frfs : sequence of MeasuredFRF
        The channels; channel (mount) names of at most 10 characters (record 6 field).
    description : str
        ID line 2 of every dataset.
    """
    import pyuff

    from ..report.atomic import atomic_path

    datasets = []
    for node, f in enumerate(frfs, start=1):
        if len(f.channel) > 10 or not f.channel:
            raise ValueError(f"channel name {f.channel!r}: a universal file holds 1–10 characters")
        data = f.complex_values if f.phase_deg is not None else f.magnitude
        per_newton = f.quantity != "displacement"
        step = np.diff(f.frequency_hz)
        even = bool(np.allclose(step, step[0], rtol=1e-9, atol=0.0))
        unit = QUANTITIES[f.quantity].split("/N")[0]
        datasets.append(
            pyuff.prepare_58(
                binary=0,
                id1=f"{f.channel} {f.axis} {f.quantity}",
                id2=description[:80] or "NONE",
                func_type=4 if per_newton else 12,
                rsp_ent_name=f.channel,
                rsp_node=node,
                rsp_dir=AXES.index(f.axis) + 1,
                ref_ent_name="NONE",
                ref_node=0,
                ref_dir=0,
                abscissa_spacing=1 if even else 0,
                abscissa_spec_data_type=18,
                abscissa_axis_units_lab="Hz",
                ordinate_spec_data_type=_UFF_NUMERATOR[f.quantity],
                ordinate_axis_units_lab=unit,
                orddenom_spec_data_type=13 if per_newton else 0,
                orddenom_axis_units_lab="N" if per_newton else "NONE",
                data=np.asarray(data),
                x=np.asarray(f.frequency_hz, dtype=float),
            )
        )
    with atomic_path(path) as temp:
        pyuff.UFF(str(temp)).write_sets(datasets, mode="overwrite")
    return Path(path)
