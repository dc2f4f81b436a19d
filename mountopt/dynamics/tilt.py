"""Static tilt: the rotation about a horizontal axis of each body standing on a mount.

A body's tilt is the norm of its two rotation coordinates about the horizontal axes (the
third rotation axis is the vertical), of those the model keeps; a held rotation is zero and
adds nothing. ``max_tilt`` (DESIGN §4) bounds the largest tilt of any body on mounts.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from .assembly import Model

__all__ = ["largest_tilt", "tilt_rows"]


def tilt_rows(model: Model, elements: Iterable[int] | None = None) -> list[list[int]]:
    """Per body standing on a mount, its horizontal-rotation coordinates.

    Parameters
    ----------
    model : Model
        The model.
    elements : iterable of int, optional
        Indices into ``model.elements`` of the mounts whose bodies count; default every mount.

    Returns
    -------
    list of list of int
        One list per carrying body, bodies in ascending index: the positions in the kept
        coordinates (``model.kept``) of its rotations about the horizontal axes, in axis
        order (empty when both are held).
    """
    if elements is None:
        elements = [s for s, e in enumerate(model.elements) if e.is_mount]
    kept = list(model.kept)
    carrying = sorted({model.elements[s].first_body for s in elements})
    return [
        [
            kept.index(6 * b + 3 + a)
            for a in range(3)
            if a != model.vertical and 6 * b + 3 + a in kept
        ]
        for b in carrying
    ]


def largest_tilt(coordinates: np.ndarray, rows: Iterable[Iterable[int]]) -> np.ndarray:
    """The largest tilt of the bodies whose rows are given [rad].

    Parameters
    ----------
    coordinates : numpy.ndarray
        Static coordinates on the kept coordinates, (..., n) [m, rad].
    rows : iterable of iterable of int
        From :func:`tilt_rows`.

    Returns
    -------
    numpy.ndarray
        max over the bodies of ‖coordinates[..., rows_b]‖, (...) [rad]; 0 without rows.
    """
    tilt = np.zeros(np.shape(coordinates)[:-1])
    for body_rows in rows:
        body_rows = list(body_rows)
        if body_rows:
            tilt = np.maximum(tilt, np.linalg.norm(coordinates[..., body_rows], axis=-1))
    return tilt
