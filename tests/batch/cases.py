"""Problems for the engine tests: the 600 kg box with linear, lossy, overdamped and
frequency-dependent candidate types, plus the shipped multi-body problems."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import mountopt
from mountopt.analysis import analyze_study, build_study
from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem

ROOT = Path(__file__).resolve().parents[2]
K = {"soft": 1.0, "medium": 2.0, "hard": 4.0}
BASE = np.array([1.0e5, 2.0e5, 1.2e5])


def rising(scale: float) -> dict:
    """A stiffening rubber table (non-decreasing in frequency), loss factor columns."""
    f = [0.0, 5.0, 20.0, 60.0, 200.0]
    return {
        "frequency_hz": f,
        "stiffness": [list(BASE * scale * g) for g in (0.85, 0.9, 1.0, 1.15, 1.3)],
        "loss_factor": [[e, e + 0.02, e] for e in (0.08, 0.09, 0.1, 0.12, 0.13)],
    }


def dipping(scale: float) -> dict:
    """A table that is not monotone in frequency (softer in the middle), damping columns."""
    f = [0.0, 10.0, 30.0, 100.0]
    return {
        "frequency_hz": f,
        "stiffness": [list(BASE * scale * g) for g in (1.0, 0.7, 1.2, 1.1)],
        "damping": [[200.0, 500.0, 200.0]] * 4,
    }


def catalog(kind: str) -> Catalog:
    """Three types soft/medium/hard of one kind: linear, loss, overdamped, tables."""
    entries = []
    for name, f in K.items():
        entry = {
            "name": name,
            "stiffness": list(BASE * f),
            "load_range": [300.0 * f, 2500.0 * f],
            "price": 10.0 + f,
            "source": "test",
        }
        if kind == "loss":
            entry["loss_factor"] = [0.12, 0.15, 0.1]
        elif kind == "overdamped":
            entry["damping"] = [4.0e4 * f, 150.0 * f, 3.0e4 * f]
        else:
            entry["damping"] = [150.0 * f, 400.0 * f, 150.0 * f]
        if kind == "tables" and name != "medium":
            entry["frequency_table"] = rising(f) if name == "soft" else dipping(f)
        if kind == "rising":
            entry["frequency_table"] = rising(f)
        entries.append(entry)
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def box(kind: str = "linear", point: bool = True, speed=(25.0, 60.0), **design):
    """The 600 kg box of tests/optimize with candidates of one kind."""
    data = box_problem(speed=speed).model_dump()
    if point:
        data["design"].update(point=[0.5, 0.9, 0.2], point_body="box")
    data["design"].update(design)
    return load_problem_dict(data, catalog=catalog(kind))


def shipped(name: str) -> mountopt.Problem:
    return mountopt.load_problem(ROOT / "problems" / name)


def reference(problem, group_choice):
    """The per-design numpy kernel: ``analyze`` of the design's own study."""
    space = design_space(problem)
    study = build_study(problem, types=space.types_of(np.asarray(group_choice)))
    return analyze_study(study)


def random_designs(problem, count: int, seed: int = 0) -> np.ndarray:
    space = design_space(problem)
    rng = np.random.default_rng(seed)
    return np.stack([rng.integers(0, n, count) for n in space.group_sizes], axis=1)
