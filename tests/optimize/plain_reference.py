"""A plain per-design evaluation of the small box problems, sharing no code with mountopt.

It reads only numbers (the box's mass, centre of gravity and inertia, the mount points, the
catalogue types of `small_problems.TYPES`, the excitation) and writes the physics out again
from DESIGN §2 and §5 with numpy and scipy: the mount Jacobian by numpy.cross (u(P) = u + φ × r,
eq. 30), C = Σ Gᵀ k G, eigh for the frequencies, one solve for the statics, a stacked numpy
solve over the running speeds for the floor force. No batching, bounds, symmetry or kernel
function, so it is an independent reference for `solve`, its evaluator and `sweep`.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .small_problems import TYPES

G = 9.80665  # m/s², standard gravity (the loader's default)
SPEEDS = 101  # DESIGN §5: T is the maximum over numpy.linspace(speed_range, 101)


@dataclass(frozen=True)
class BoxCase:
    """The numbers of `small_problems.box_problem` (same defaults)."""

    x0: float = 0.12
    z0: float = 0.03
    speed: tuple[float, float] = (25.0, 60.0)
    ratio: float = 1.4142135623730951
    mass: float = 600.0
    size: tuple[float, float, float] = (1.4, 0.7, 0.9)
    height: float = 0.45
    points: tuple = ((0.6, 0.0, 0.4), (0.6, 0.0, -0.4), (-0.6, 0.0, 0.4), (-0.6, 0.0, -0.4))
    force_at: tuple[float, float, float] = (0.3, 0.7, 0.1)
    direction: tuple[float, float, float] = (0.2, 1.0, 0.1)
    amplitude: float = 100.0


@dataclass(frozen=True)
class PlainDesign:
    types: tuple[str, ...]
    frequency_hz: np.ndarray
    load_n: np.ndarray
    isolation_ok: bool
    load_ok: bool
    transmissibility: float
    cost: float

    @property
    def feasible(self) -> bool:
        return self.isolation_ok and self.load_ok


def _jacobian(point: np.ndarray, cog: np.ndarray) -> np.ndarray:
    """Rows: displacement of the point along x, y, z per (u, φ); columns by unit motions."""
    r = point - cog
    columns = []
    for j in range(6):
        u, phi = np.zeros(3), np.zeros(3)
        (u if j < 3 else phi)[j % 3] = 1.0
        columns.append(u + np.cross(phi, r))
    return np.array(columns).T


def evaluate(case: BoxCase, types: tuple[str, ...]) -> PlainDesign:
    """Frequencies, loads, constraints and objectives of one design."""
    ax, ay, az = case.size
    m = case.mass
    mass = np.diag([m, m, m, m / 12 * (ay**2 + az**2), m / 12 * (ax**2 + az**2),
                    m / 12 * (ax**2 + ay**2)])  # fmt: skip
    cog = np.array([case.x0, case.height, case.z0])
    jacobians = [_jacobian(np.array(p), cog) for p in case.points]
    k = [np.array(TYPES[t][0]) for t in types]
    b = [np.array(TYPES[t][1]) for t in types]
    stiffness = sum(j.T @ np.diag(ks) @ j for j, ks in zip(jacobians, k, strict=True))
    damping = sum(j.T @ np.diag(bs) @ j for j, bs in zip(jacobians, b, strict=True))
    freq = np.sqrt(scipy.linalg.eigh(stiffness, mass, eigvals_only=True)) / (2 * np.pi)
    low, high = case.speed
    isolation_ok = not np.any((freq >= low / case.ratio) & (freq <= high * case.ratio))
    weight = np.array([0.0, -m * G, 0.0, 0.0, 0.0, 0.0])
    static = scipy.linalg.solve(stiffness, weight, assume_a="pos")
    load = np.array([-(ks[1] * (j @ static)[1]) for j, ks in zip(jacobians, k, strict=True)])
    ranges = [TYPES[t][2] for t in types]
    load_ok = all(lo <= f <= hi for f, (lo, hi) in zip(load, ranges, strict=True))
    direction = np.array(case.direction) / np.linalg.norm(case.direction)
    force = case.amplitude * direction
    arm = np.array(case.force_at) - cog
    generalised = np.concatenate([force, np.cross(arm, force)])
    omega = 2 * np.pi * np.linspace(low, high, SPEEDS)[:, None, None]
    z = stiffness - omega**2 * mass + 1j * omega * damping  # (speeds, 6, 6)
    delta = np.linalg.solve(z, np.broadcast_to(generalised, (SPEEDS, 6))[..., None])[..., 0]
    total = sum(
        (ks + 1j * omega[:, :, 0] * bs) * (delta @ j.T)
        for j, ks, bs in zip(jacobians, k, b, strict=True)
    )
    worst = float(np.max(np.linalg.norm(total, axis=1))) / case.amplitude
    cost = float(sum(TYPES[t][3] for t in types))
    return PlainDesign(tuple(types), freq, load, isolation_ok, load_ok, worst, cost)


@functools.cache
def every_design(case: BoxCase, candidates=tuple(TYPES)) -> tuple[PlainDesign, ...]:
    """All designs, in the flat order of the design space (mount M1 slowest)."""
    return tuple(evaluate(case, combo) for combo in itertools.product(candidates, repeat=4))
