"""Peak frequencies of the lathe's vertical mount displacement by a second method."""

from __future__ import annotations

import numpy as np
import scipy.optimize

from mountopt.dynamics import assemble, response_direct


def true_vertical_peaks(study) -> dict[str, float]:
    """Frequency of the largest vertical displacement at each mount [Hz], by direct solve."""
    model = study.model
    (excitation,) = study.excitations
    matrices = assemble(model)
    load = model.point_load(excitation.body, excitation.point, excitation.force)
    vertical = model.vertical
    peaks = {}
    for element in model.mounts:
        row = model.point_jacobian(element.first_body, element.position)[vertical]

        def minus_amplitude(f, row=row):
            delta = response_direct(matrices, load, np.array([2 * np.pi * f]))
            return -abs(delta[0] @ row)

        grid = np.linspace(3.0, 9.0, 601)
        start = grid[np.argmin([minus_amplitude(f) for f in grid])]
        best = scipy.optimize.minimize_scalar(
            minus_amplitude,
            bounds=(start - 0.02, start + 0.02),
            method="bounded",
            options={"xatol": 1e-7},
        )
        peaks[element.name] = float(best.x)
    return peaks
