"""A rigid box machine on mounts, as the data of a problem file: the start of a design study.

:func:`box_machine` writes the data of one rigid body (a box of given mass and size, or given
inertia) standing on mounts at given points, loaded by one constant harmonic force, with a
running-speed range and a ``[design]`` table. The data is what a problem file holds (DESIGN
§3), so it loads with :func:`mountopt.model.edit.problem_from_dict` (or
``Problem.from_dict``) through the same checks as a file, and edits like any other data
(add a body, joints, other excitations) before it does; :func:`four_joints` writes the joints
of a second body on the box at the corners of a rectangle (the genset's engine on its frame).
The benchmarks and the tests build their box machines with them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["box_inertia", "box_machine", "corner_points", "four_joints"]


def box_inertia(mass: float, size: Sequence[float]) -> list[list[float]]:
    """The inertia tensor of a homogeneous box about its centre, global axes [kg m²].

    Parameters
    ----------
    mass : float
        Mass [kg].
    size : (float, float, float)
        Edge lengths along x, y, z [m].

    Returns
    -------
    list of list of float
        m/12 · diag(a_y² + a_z², a_x² + a_z², a_x² + a_y²) (DESIGN §2), as nested lists.
    """
    ax, ay, az = size
    return [
        [mass / 12 * (ay**2 + az**2), 0, 0],
        [0, mass / 12 * (ax**2 + az**2), 0],
        [0, 0, mass / 12 * (ax**2 + ay**2)],
    ]


def corner_points(half_x: float, half_z: float, y: float = 0.0) -> dict[str, list[float]]:
    """Four mounts ``M1``–``M4`` at (±half_x, y, ±half_z) [m]: (+,+), (+,−), (−,+), (−,−)."""
    signs = [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    return {f"M{i + 1}": [sx * half_x, y, sz * half_z] for i, (sx, sz) in enumerate(signs)}


def four_joints(
    bodies: Sequence[str],
    xs: Sequence[float],
    zs: Sequence[float],
    y: float,
    *,
    stiffness: float = 2e8,
    rotational_stiffness: float = 1e6,
) -> list[dict[str, Any]]:
    """The ``[[joints]]`` data of four joints ``J1``–``J4`` at the corners of a rectangle.

    Parameters
    ----------
    bodies : (str, str)
        The two bodies each joint links, in file order (e.g. ``("engine", "frame")``).
    xs, zs : (float, float)
        The rectangle's two x and two z coordinates [m]; the joints are at (x, y, z) for x in
        `xs`, then z in `zs`: (x₀, z₀), (x₀, z₁), (x₁, z₀), (x₁, z₁).
    y : float
        Their common height [m].
    stiffness : float
        Translational stiffness on each local axis [N/m]; the default is stiff against
        mounts of 10⁵–10⁶ N/m.
    rotational_stiffness : float
        Rotational stiffness about each local axis [N m/rad].

    Returns
    -------
    list of dict
        One entry per joint (``name``, ``bodies``, ``at``, ``stiffness``,
        ``rotational_stiffness``), for ``data["joints"]``.

    Examples
    --------
    >>> [j["at"] for j in four_joints(("engine", "frame"), (-0.5, 0.6), (-0.3, 0.3), 0.35)]
    [[-0.5, 0.35, -0.3], [-0.5, 0.35, 0.3], [0.6, 0.35, -0.3], [0.6, 0.35, 0.3]]
    """
    corners = [(x, z) for x in xs for z in zs]
    if len(corners) != 4:
        raise ValueError("four_joints takes two x and two z coordinates")
    return [
        {
            "name": f"J{i + 1}",
            "bodies": list(bodies),
            "at": [x, y, z],
            "stiffness": [stiffness] * 3,
            "rotational_stiffness": [rotational_stiffness] * 3,
        }
        for i, (x, z) in enumerate(corners)
    ]


def box_machine(
    name: str,
    mass: float,
    cog: Sequence[float],
    mounts: Mapping[str, Sequence[float]],
    *,
    size: Sequence[float] | None = None,
    inertia: Sequence[Sequence[float]] | None = None,
    body: str = "box",
    types: Sequence[str] | None = None,
    force: Mapping[str, Any] | None = None,
    speed_range: Sequence[float] = (25.0, 60.0),
    design: Mapping[str, Any] | None = None,
    points: int = 11,
) -> dict[str, Any]:
    """The data of a problem file: one rigid box on mounts, one force, one speed range.

    Parameters
    ----------
    name : str
        Problem name.
    mass : float
        Mass of the box [kg].
    cog : (float, float, float)
        Its centre of gravity [m].
    mounts : mapping of str to (float, float, float)
        Mount name → point [m], in file order.
    size : (float, float, float), optional
        Edge lengths [m]: the inertia of a homogeneous box (:func:`box_inertia`).
    inertia : 3×3 nested sequence, optional
        The inertia tensor about the centre of gravity [kg m²]; exactly one of `size` and
        `inertia` is given.
    body : str
        Name of the body.
    types : sequence of str, optional
        Candidate catalogue types of every mount (``types``, the design freedom of ``solve``
        and ``sweep``); set a mount's ``type`` in the returned data to analyse one design.
    force : mapping, optional
        The excitation ``f``: ``at`` [m], ``direction`` [-], ``amplitude`` [N]. Default: 100 N
        vertical at (0, 1, 0) m.
    speed_range : (float, float)
        ``operation.speed_range`` [Hz].
    design : mapping, optional
        The ``[design]`` table (objective, isolation ratio, limits).
    points : int
        ``analysis.points``: frequency points of the response grid.

    Returns
    -------
    dict
        Problem data without ``catalogs``: add them (paths, shipped names or
        :class:`~mountopt.model.Catalog` objects) before loading.

    Raises
    ------
    ValueError
        When neither or both of `size` and `inertia` are given.

    Examples
    --------
    >>> from mountopt.model.machines import box_machine, corner_points
    >>> data = box_machine("press", 900.0, [0.1, 0.5, 0.0], corner_points(0.6, 0.4),
    ...                    size=[1.4, 0.9, 0.9], types=["ES 1x50", "ES 2x50"],
    ...                    speed_range=[20.0, 40.0])
    >>> data["catalogs"] = ["es"]
    >>> problem = mountopt.Problem.from_dict(data)  # doctest: +SKIP
    """
    if (size is None) == (inertia is None):
        raise ValueError("box_machine takes exactly one of size and inertia")
    tensor = box_inertia(mass, size) if size is not None else [list(row) for row in inertia]
    excitation = {"at": [0.0, 1.0, 0.0], "direction": [0.0, 1.0, 0.0], "amplitude": 100.0}
    excitation.update(force or {})
    entries = []
    for mount_name, at in mounts.items():
        entry: dict[str, Any] = {"name": mount_name, "body": body, "at": list(at)}
        if types is not None:
            entry["types"] = list(types)
        entries.append(entry)
    return {
        "name": name,
        "bodies": [{"name": body, "mass": mass, "cog": list(cog), "inertia": tensor}],
        "mounts": entries,
        "analysis": {"points": points},
        "excitations": [
            {
                "name": "f",
                "body": body,
                "at": list(excitation["at"]),
                "direction": list(excitation["direction"]),
                "amplitude": excitation["amplitude"],
            }
        ],
        "operation": {"speed_range": list(speed_range)},
        "design": dict(design or {}),
    }
