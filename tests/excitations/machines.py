"""Small machines for the excitation tests, written as problem data (SI units)."""

from __future__ import annotations

import numpy as np

from mountopt.model.loading import load_problem_dict

MASS = 800.0  # kg
K_VERTICAL = 4.0e6  # N/m: f_n = √(k/m)/2π = 11.25 Hz
C_VERTICAL = 4.0e3  # N s/m: ζ = c / (2√(km)) = 0.0354


def sdof_data(excitations, operation=None, speeds=None, points=301) -> dict:
    """One body on one mount at its centre of mass, only the vertical coordinate kept."""
    data = {
        "name": "sdof",
        "bodies": [
            {
                "name": "b",
                "mass": MASS,
                "cog": [0.0, 0.5, 0.0],
                "inertia": [[50.0, 0, 0], [0, 60.0, 0], [0, 0, 70.0]],
            }
        ],
        "mounts": [
            {
                "name": "M",
                "body": "b",
                "at": [0.0, 0.5, 0.0],
                "stiffness": [1.0e6, K_VERTICAL, 1.0e6],
                "damping": [1.0e3, C_VERTICAL, 1.0e3],
            }
        ],
        "analysis": {"dofs": ["y"], "band": [0.5, 60.0], "points": points},
        "excitations": excitations,
    }
    if operation is not None:
        data["operation"] = operation
    if speeds is not None:
        data["analysis"]["speeds"] = speeds
    return data


def sdof(excitations, operation=None, speeds=None, points=301):
    """The validated single-coordinate problem of :func:`sdof_data`."""
    return load_problem_dict(sdof_data(excitations, operation, speeds, points))


def natural_hz() -> float:
    """Undamped natural frequency of the single-coordinate machine [Hz]."""
    return float(np.sqrt(K_VERTICAL / MASS) / (2 * np.pi))
