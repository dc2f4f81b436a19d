"""The objective values of screened designs, and which of them meet the response bounds.

One function for the type search's ranking (:mod:`mountopt.optimize.discrete`), its seeds
(:mod:`mountopt.optimize.incumbent`), the region search and ``solve``'s written design.
"""

from __future__ import annotations

import numpy as np

from ..batch import per_mount
from .evaluate import Evaluation, LayoutEvaluator

__all__ = ["objective_values"]


def objective_values(
    evaluator: LayoutEvaluator, choices: np.ndarray, kind: str, screen: Evaluation | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Objective values of screened designs, and which of them meet the response bounds.

    Parameters
    ----------
    evaluator : LayoutEvaluator
        The evaluator.
    choices : numpy.ndarray
        Per-group choices, (D, n_groups).
    kind : str
        ``transmissibility``, ``floor_force``, ``displacement``, ``cost``,
        ``floor_transmissibility`` or ``floor_motion``.
    screen : Evaluation, optional
        A nominal screen of ``choices``: its static state is reused by the responses.
    """
    design = evaluator.space.problem.design
    ok = np.ones(len(choices), dtype=bool)
    values = {}
    if (
        kind in ("transmissibility", "displacement")
        or design.max_transmissibility is not None
        or design.max_displacement is not None
    ):
        values["transmissibility"], values["displacement"] = evaluator.responses(
            choices, screen=screen
        )
        if design.max_transmissibility is not None:
            ok &= values["transmissibility"] <= design.max_transmissibility
        if design.max_displacement is not None:
            ok &= values["displacement"] <= design.max_displacement
    if kind == "floor_force":
        values["floor_force"] = evaluator.floor_force(choices)
    if kind in ("floor_transmissibility", "floor_motion") or design.max_floor_motion is not None:
        values["floor_transmissibility"], values["floor_motion"] = evaluator.floor_responses(
            choices
        )
        if design.max_floor_motion is not None:
            ok &= values["floor_motion"] <= design.max_floor_motion
    if kind == "decoupling":
        values["decoupling"] = 1.0 - evaluator.screen(choices).decoupling  # minimise 1 − worst
    if kind == "cost":
        chosen = evaluator.space.mount_indices(choices)
        values["cost"] = per_mount(evaluator.candidates.price, chosen).sum(axis=1)  # nan: no price
    result = values[kind]
    if np.any(np.isnan(result[ok])):
        raise ValueError(
            f"objective {kind!r} is undefined for this problem (it needs "
            + {
                "transmissibility": "[operation] speed_range and a force or unbalance",
                "floor_force": "[operation] speed_range and excitations",
                "displacement": "[operation] speed_range, excitations and point",
                "floor_transmissibility": "floor_excitations and point",
                "floor_motion": "floor_excitations and point",
                "cost": "a price on every candidate",
                "decoupling": "suspension modes",
            }[kind]
            + ")"
        )
    return result, ok
