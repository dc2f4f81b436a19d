"""Problems as data, and edited copies of them: the library side of a design study.

A :class:`~mountopt.model.problem.Problem` is immutable. :func:`problem_to_dict` writes it as
the data of a problem file (plain lists, dicts, floats and strings, SI units), and
:func:`problem_from_dict` builds one from such data, through the same loader and the same
checks as a file. The edits (:func:`with_types`, :func:`with_positions`,
:func:`with_stiffness_scale`) change that data and load it again, so an edited problem is
validated exactly as the edited file would be, and a bad value raises the
:class:`~mountopt.model.errors.InputError` the file would, naming the problem file and the
field (``mounts[2].type``).

``Problem`` calls these functions from its methods of the same names.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mountopt.model.catalog import FrequencyTable, ResolvedMountType
from mountopt.model.errors import InputError, show, unknown_name_message

if TYPE_CHECKING:
    from mountopt.model.problem import Problem

__all__ = [
    "check_factor",
    "label_of",
    "problem_from_dict",
    "problem_to_dict",
    "same_problem",
    "scaled_type",
    "with_positions",
    "with_stiffness_scale",
    "with_types",
]


def label_of(problem: Problem) -> str:
    """How errors name a problem: its file, or ``<problem>`` for one built from data."""
    return "<problem>" if problem.path is None else str(problem.path)


def problem_from_dict(
    data: Mapping[str, Any],
    base_dir: str | os.PathLike[str] = ".",
    *,
    label: str = "<problem>",
    path: Path | None = None,
) -> Problem:
    """Build a validated problem from the data of a problem file.

    Parameters
    ----------
    data : mapping
        The keys of a problem file (DESIGN §3). ``catalogs`` may mix paths (relative to
        `base_dir`), names of shipped catalogues (``"es"``) and :class:`Catalog` objects.
    base_dir : str or os.PathLike
        The folder relative paths (catalogues, spectrum files) are read from.
    label : str
        How errors name the data.
    path : pathlib.Path, optional
        The problem file the data stands for (kept as ``problem.path``).

    Returns
    -------
    Problem
        The problem, with its catalogue bound.

    Raises
    ------
    InputError
        Naming `label` and the field, as for a file.
    """
    from mountopt.model.loading import load_problem_from_data

    return load_problem_from_data(data, Path(base_dir), label, path)


def problem_to_dict(problem: Problem) -> dict[str, Any]:
    """The data of a problem file that gives the same problem again.

    Every number is a float in SI units, every vector a list; keys whose value is absent
    (None) are left out. Catalogue paths and spectrum files become absolute paths, so the
    data loads from any folder; shipped catalogues stay names and catalogue objects stay
    objects.

    Parameters
    ----------
    problem : Problem
        Any validated problem.

    Returns
    -------
    dict
        Data for :func:`problem_from_dict` (and, without catalogue objects, for a TOML file).
    """
    data = problem.model_dump(mode="json", exclude_none=True)
    data["catalogs"] = list(problem._catalog_sources) or list(problem.catalogs)
    base = problem._base_dir
    for floor in data.get("floor_excitations", []):
        if "spectrum_file" in floor and base is not None:
            floor["spectrum_file"] = os.path.abspath(base / floor["spectrum_file"])
    return data


def same_problem(a: Problem, b: Problem) -> bool:
    """Whether two problems describe the same model: equal data and equal catalogues."""
    if a is b:
        return True
    if _types(a) != _types(b):
        return False
    da, db = problem_to_dict(a), problem_to_dict(b)
    da["catalogs"] = db["catalogs"] = None  # where a type comes from is not the model
    return da == db and a._floor_spectra == b._floor_spectra


def _types(problem: Problem) -> list[ResolvedMountType]:
    """The problem's mount types, without the file each was read from."""
    return [dataclasses.replace(t, catalog_file="") for t in problem.catalog]


def _edited(problem: Problem, data: dict[str, Any]) -> Problem:
    """Load edited data with the problem's own folder, file label and path."""
    base = problem._base_dir or Path(".")
    return problem_from_dict(data, base, label=label_of(problem), path=problem.path)


def _mount_index(problem: Problem, name: object, kind: str) -> int:
    names = [m.name for m in problem.mounts]
    if isinstance(name, str) and name in names:
        return names.index(name)
    raise InputError(
        label_of(problem),
        "mounts",
        f"{kind}: {unknown_name_message('mount', str(name), names)}",
    )


def _check_mapping(problem: Problem, changes: object, what: str) -> Mapping[Any, Any]:
    if not isinstance(changes, Mapping):
        kind = type(changes).__name__
        raise TypeError(f"{what} takes a mapping {{mount name: value}}, got {kind}")
    return changes


def _edit_mounts(
    problem: Problem,
    changes: object,
    what: str,
    change: Callable[[dict[str, Any], Any], None],
) -> Problem:
    """The problem's data with ``change(mount data, value)`` applied to each named mount,
    loaded again; `what` names the edit in errors."""
    data = problem_to_dict(problem)
    for name, value in _check_mapping(problem, changes, what).items():
        change(data["mounts"][_mount_index(problem, name, what)], value)
    return _edited(problem, data)


def _setter(key: str) -> Callable[[dict[str, Any], Any], None]:
    """A change that sets one field of a mount (numpy values as plain Python)."""

    def set_value(mount: dict[str, Any], value: Any) -> None:
        mount[key] = _plain(value)

    return set_value


def with_types(problem: Problem, types: Mapping[str, str]) -> Problem:
    """A copy of `problem` in which the named mounts have the given catalogue types.

    The mount's ``type`` (the design as written, which ``analyze`` uses) becomes the new
    type; explicit stiffness and damping of the mount are removed. Its candidate ``types``
    for ``solve`` and ``sweep`` are kept.

    Parameters
    ----------
    problem : Problem
        The problem to edit.
    types : mapping of str to str
        Mount name → catalogue type name.

    Returns
    -------
    Problem
        The edited copy, loaded through the same checks as a file.

    Raises
    ------
    InputError
        For an unknown mount (field ``mounts``) or a type the catalogue lacks (field
        ``mounts[i].type``, as the edited file would report it).
    """

    def retype(mount: dict[str, Any], type_name: Any) -> None:
        for key in ("stiffness", "damping", "rotational_stiffness", "rotational_damping"):
            mount.pop(key, None)
        mount["type"] = type_name

    return _edit_mounts(problem, types, "with_types", retype)


def with_positions(problem: Problem, positions: Mapping[str, Sequence[float]]) -> Problem:
    """A copy of `problem` in which the named mounts stand at new points.

    Parameters
    ----------
    problem : Problem
        The problem to edit.
    positions : mapping of str to (float, float, float)
        Mount name → new ``at`` [m] (global axes).

    Returns
    -------
    Problem
        A new validated problem. A mount's ``region`` (the freedom of ``solve``) is kept.

    Raises
    ------
    InputError
        For an unknown mount, or a point that is not three finite numbers (field
        ``mounts[i].at``).
    """
    return _edit_mounts(problem, positions, "with_positions", _setter("at"))


def with_stiffness_scale(problem: Problem, factors: Mapping[str, float]) -> Problem:
    """A copy of `problem` in which the named mounts are stiffer or softer by a factor.

    The factor is the mount's ``stiffness_scale`` (DESIGN §3 extension): it multiplies the
    stiffness of whatever type the mount takes (or its explicit stiffness), its rotational
    stiffness and the forces of a force–deflection curve; damping and the load rating stay
    as catalogued. This is how the tolerance study perturbs a mount.

    Parameters
    ----------
    problem : Problem
        The problem to edit.
    factors : mapping of str to float
        Mount name → factor, finite and > 0 [-]; it replaces the mount's present factor.

    Returns
    -------
    Problem
        The copy with those factors, validated.

    Raises
    ------
    InputError
        For an unknown mount, or a factor that is not a finite number > 0 (field
        ``mounts[i].stiffness_scale``).
    """
    return _edit_mounts(problem, factors, "with_stiffness_scale", _setter("stiffness_scale"))


def _plain(value: Any) -> Any:
    """numpy scalars and arrays as Python floats and lists (the validator is strict)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    return value


def scaled_type(mount_type: ResolvedMountType, factor: float) -> ResolvedMountType:
    """A mount type with its stiffness multiplied by `factor`.

    Scaled: ``stiffness``, ``rotational_stiffness``, the forces of ``force_deflection`` and
    the stiffness of a ``frequency_table``. Unchanged: the name, damping, loss factor, the load
    rating and the dynamic ratio (the sweep's tolerance study perturbs a type the same way).

    Parameters
    ----------
    mount_type : ResolvedMountType
        The catalogue type.
    factor : float
        Stiffness factor, > 0 [-].

    Returns
    -------
    ResolvedMountType
        `mount_type` itself for a factor of 1.
    """
    if factor == 1.0:
        return mount_type

    def times(v: tuple[float, ...]) -> Any:
        return tuple(x * factor for x in v)

    curve = mount_type.force_deflection
    table = mount_type.frequency_table
    return dataclasses.replace(
        mount_type,
        stiffness=times(mount_type.stiffness),
        rotational_stiffness=times(mount_type.rotational_stiffness),
        force_deflection=None if curve is None else tuple((d, f * factor) for d, f in curve),
        frequency_table=None
        if table is None
        else FrequencyTable(
            table.frequency_hz,
            tuple(times(row) for row in table.stiffness),
            table.loss_factor,
            table.damping,
        ),
    )


def check_factor(value: float) -> float:
    """Validator of ``stiffness_scale``: a finite number > 0."""
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"stiffness_scale must be a finite number > 0 (got {show(value)})")
    return value
