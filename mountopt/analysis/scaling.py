"""A study with some mounts made stiffer or softer, or more or less damped (bookkeeping)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from ..dynamics import Model
from ..dynamics.nonlinear import ForceDeflectionCurve
from .build import Study

__all__ = ["scaled_study"]


def scaled_study(
    study: Study, stiffness: Mapping[str, float], damping: Mapping[str, float]
) -> Study:
    """The study with the named mounts' stiffness and damping multiplied by factors.

    A stiffness factor multiplies the translational and rotational stiffness of the mount
    (and the forces of its force–deflection curve, if its type has one); a damping factor
    multiplies its viscous damping (translational and rotational) and its loss factor.

    Parameters
    ----------
    study : Study
        The study (:func:`mountopt.analysis.build_study`).
    stiffness, damping : mapping
        Mount name → factor [-]; mounts not named keep factor 1.
    """
    elements = []
    curves: dict[int, ForceDeflectionCurve] = dict(study.curves)
    for index, e in enumerate(study.model.elements):
        if not e.is_mount:
            elements.append(e)
            continue
        k = float(stiffness.get(e.name, 1.0))
        b = float(damping.get(e.name, 1.0))
        elements.append(
            replace(
                e,
                stiffness=e.stiffness * k,
                rotational_stiffness=e.rotational_stiffness * k,
                damping=e.damping * b,
                rotational_damping=e.rotational_damping * b,
                loss_factor=e.loss_factor * b,
            )
        )
        if index in curves and k != 1.0:
            curve = curves[index]
            curves[index] = ForceDeflectionCurve(curve.deflection, curve.force_points * k)
    model = study.model
    scaled = Model(
        model.bodies,
        tuple(elements),
        dofs=model.dofs,
        vertical=model.vertical,
        gravity=model.gravity,
    )
    return replace(study, model=scaled, curves=curves)
