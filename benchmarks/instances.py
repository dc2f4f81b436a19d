"""Benchmark instances of issue 13's target table, as problems built in memory.

Each builder returns a validated :class:`mountopt.Problem` (``load_problem_dict`` with an
in-memory catalogue), so ``bench_sweep.py``, ``bench_solve.py`` and the CLI (via
:func:`write_files`) time the same spaces:

- :func:`single_body` — one rigid body on ``mounts`` mounts × ``types`` linear types, the
  centre of gravity off-centre in x and a seventh mount off the symmetry
  lines (asymmetric); ``isolation_binds=False`` puts the
  running speeds far above every suspension mode (the frequency bounds prune nothing);
- :func:`genset` — the two-body kind: an engine on a base frame (joined by stiff joints),
  the frame on ``mounts`` mounts × ``types`` types with force–deflection curves.

Sizes used: 7 × 5 = 78 125 (sweep throughput), 6 × 10 = 10⁶ (isolation never binds; the
genset), 8 × 10 = 10⁸ (large search).
"""

from __future__ import annotations

import json
from pathlib import Path

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, four_joints

__all__ = ["genset", "linear_types", "single_body", "write_files"]


def linear_types(count: int, grade: float = 1.4, loss: float = 0.0) -> list[dict]:
    """``count`` linear types, stiffness graded ×``grade`` overall, ratings and prices rising."""
    out = []
    for t in range(count):
        f = grade ** (t * 4 / max(count - 1, 1))
        entry = {
            "name": f"T{t}",
            "stiffness": [1.2e5 * f, 3.0e5 * f, 1.6e5 * f],
            "damping": [300.0 * f**0.5, 900.0 * f**0.5, 300.0 * f**0.5],
            "load_range": [600.0 * f, 5000.0 * f],
            "price": 20.0 + 6.0 * t,
            "source": "benchmark",
        }
        if loss:
            entry["loss_factor"] = [loss] * 3
            del entry["damping"]
        out.append(entry)
    return out


def curve_types(count: int) -> list[dict]:
    """``count`` progressive rubber types with force–deflection curves."""
    out = []
    for t in range(count):
        f = 1.3 ** (t * 4 / max(count - 1, 1))
        deflection = [0.0, 0.002, 0.004, 0.006, 0.008, 0.012]
        force = [0.0, 900.0, 1900.0, 3100.0, 4600.0, 8800.0]
        out.append(
            {
                "name": f"C{t}",
                "stiffness": [2.2e5 * f, 4.5e5 * f, 2.6e5 * f],
                "damping": [400.0 * f**0.5, 1000.0 * f**0.5, 400.0 * f**0.5],
                "force_deflection": [[d, p * f] for d, p in zip(deflection, force, strict=True)],
                "dynamic_ratio": 1.3,
                "load_range": [500.0 * f, 7000.0 * f],
                "price": 30.0 + 5.0 * t,
                "source": "benchmark",
            }
        )
    return out


def _points(mounts: int) -> list[tuple[float, float]]:
    base = [(-0.9, -0.45), (-0.9, 0.45), (0.0, -0.45), (0.0, 0.45), (0.9, -0.45), (0.9, 0.45)]
    extra = [(0.3, 0.0), (-0.4, 0.0), (0.55, 0.2), (-0.6, -0.2)]
    return (base + extra)[:mounts]


def _base(name, body, mass, cog, principal, mounts, candidates, force, speed, design) -> dict:
    """A box machine (:func:`mountopt.model.machines.box_machine`) with diagonal inertia
    ``principal`` [kg m²] on the first ``mounts`` of :func:`_points`, at floor level."""
    return box_machine(
        name,
        mass,
        cog,
        {f"M{i + 1}": [x, 0.0, z] for i, (x, z) in enumerate(_points(mounts))},
        inertia=[[principal[0], 0, 0], [0, principal[1], 0], [0, 0, principal[2]]],
        body=body,
        types=candidates,
        force=force,
        speed_range=speed,
        design=design,
    )


def single_body(
    mounts: int = 7,
    types: int = 5,
    isolation_binds: bool = True,
    objective: str = "transmissibility",
    loss: float = 0.0,
) -> tuple[dict, list[dict]]:
    """Problem data and catalogue of one 1800 kg body (asymmetric CoG)."""
    speed = [22.0, 60.0] if isolation_binds else [150.0, 300.0]
    data = _base(
        f"single body {mounts} x {types}" + ("" if isolation_binds else " (free band)"),
        "m",
        1800.0,
        [0.13, 0.5, 0.0],
        [1800.0 * 0.12, 1800.0 * 0.3, 1800.0 * 0.25],
        mounts,
        [f"T{t}" for t in range(types)],
        {"at": [0.4, 1.0, 0.0], "direction": [0.0, 1.0, 0.2]},
        speed,
        {"objective": objective, "isolation_ratio": 2.0},
    )
    return data, linear_types(types, loss=loss)


def genset(mounts: int = 6, types: int = 10) -> tuple[dict, list[dict]]:
    """Problem data and catalogue of a 2-body genset: engine on a frame, frame on mounts."""
    data = _base(
        f"genset 2 bodies, {mounts} x {types}",
        "frame",
        600.0,
        [0.05, 0.15, 0.0],
        [40.0, 160.0, 130.0],
        mounts,
        [f"C{t}" for t in range(types)],
        None,
        [25.0, 50.0],
        {"objective": "transmissibility", "isolation_ratio": 1.5},
    )
    data["bodies"].append(
        {
            "name": "engine",
            "mass": 1400.0,
            "cog": [0.2, 0.65, 0.03],
            "inertia": [[110.0, 0, 0], [0, 260.0, 0], [0, 0, 220.0]],
        }
    )
    data["joints"] = four_joints(("engine", "frame"), (-0.5, 0.6), (-0.3, 0.3), 0.35)
    data["excitations"] = [
        {
            "name": "unbalance",
            "body": "engine",
            "at": [0.2, 0.8, 0.0],
            "direction": [0.0, 1.0, 0.3],
            "amplitude": 250.0,
        }
    ]
    return data, curve_types(types)


def load(data_and_types: tuple[dict, list[dict]]):
    """The validated problem of a builder's output."""
    data, entries = data_and_types
    catalog = Catalog.from_data([("bench.toml", {"family": "B", "types": entries})])
    return load_problem_dict(data, catalog=catalog)


def write_files(folder: Path, data_and_types: tuple[dict, list[dict]], stem: str) -> Path:
    """The same problem as TOML files (problem + catalogue), for CLI runs."""

    def value(v) -> str:
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list | tuple):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v)) if isinstance(v, float) else str(v)

    data, entries = data_and_types
    cat = ['family = "B"']
    for t in entries:
        cat.append("[[types]]")
        cat += [f"{k} = {value(v)}" for k, v in t.items()]
    (folder / f"{stem}-catalog.toml").write_text("\n".join(cat) + "\n")
    lines = [f"name = {value(data['name'])}", f'catalogs = ["{stem}-catalog.toml"]']
    for key in ("bodies", "joints", "mounts", "excitations"):
        for item in data.get(key, []):
            lines.append(f"[[{key}]]")
            lines += [f"{k} = {value(v)}" for k, v in item.items()]
    for key in ("analysis", "operation", "design"):
        lines.append(f"[{key}]")
        lines += [f"{k} = {value(v)}" for k, v in data[key].items()]
    path = folder / f"{stem}.toml"
    path.write_text("\n".join(lines) + "\n")
    return path
