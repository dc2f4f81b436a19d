"""The catalogues shipped with mountopt, found by name (``catalogs = ["es"]``).

The catalogue files live in the top-level ``catalogs/`` folder of the source tree. A wheel
carries the same files as package data in ``mountopt/catalogs/`` (``pyproject.toml`` maps the
folder onto that package), so one copy of each file serves both: :func:`shipped_catalog_dir`
returns the installed folder when there is one and the source tree's otherwise.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["is_catalog_name", "shipped_catalog_dir", "shipped_catalogs"]

_PACKAGE = Path(__file__).resolve().parents[1]  # .../mountopt


def shipped_catalog_dir() -> Path:
    """Return the folder of the shipped catalogue files.

    Returns
    -------
    pathlib.Path
        ``mountopt/catalogs/`` of an installed wheel, else the ``catalogs/`` folder next to
        the ``mountopt`` package in a source tree (which may not exist in a broken install).
    """
    installed = _PACKAGE / "catalogs"
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / "catalogs"


def shipped_catalogs() -> dict[str, Path]:
    """Return the shipped catalogues by name (the file name without ``.toml``).

    Returns
    -------
    dict of str to pathlib.Path
        For example ``{"es": .../es.toml, "es-hardness": .../es-hardness.toml}``, sorted by
        name.
    """
    folder = shipped_catalog_dir()
    files = sorted(folder.glob("*.toml"), key=lambda f: f.stem) if folder.is_dir() else []
    return {f.stem: f for f in files}


def is_catalog_name(entry: str) -> bool:
    """Whether a ``catalogs`` entry is the name of a shipped catalogue rather than a path.

    A name has no folder separator and no ``.toml`` suffix, and a shipped catalogue of that
    name exists (it is used even if a file of that name exists too); anything else is a
    path relative to the problem file.

    Parameters
    ----------
    entry : str
        One entry of a problem's ``catalogs``.

    Returns
    -------
    bool
        True for a shipped catalogue's name.
    """
    if "/" in entry or os.sep in entry or entry.endswith(".toml"):
        return False
    return entry in shipped_catalogs()
