"""Universal-file dataset 58 (FRF) written by pyuff, for the measured-data readers' tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def dataset(**fields) -> dict:
    """A pyuff dataset 58: receptance of sensor M2 (+Y) to a hammer at node 9 (−Y), 41 lines
    0–20 Hz in mm/N; `fields` replace any of pyuff's fields (``data`` the values)."""
    import pyuff

    freq = np.linspace(0.0, 20.0, 41)
    values = fields.pop("data", (1.0 + 2.0j) * 1e-6 / (1.0 + freq))
    base = dict(
        binary=0,
        func_type=4,
        rsp_ent_name="M2",
        rsp_node=2,
        rsp_dir=2,
        ref_ent_name="hammer",
        ref_node=9,
        ref_dir=-2,
        abscissa_spacing=1,
        abscissa_spec_data_type=18,
        abscissa_axis_units_lab="Hz",
        ordinate_spec_data_type=8,
        ordinate_axis_units_lab="mm",
        orddenom_spec_data_type=13,
        orddenom_axis_units_lab="N",
        data=values,
        x=freq,
    )
    base.update(fields)
    return pyuff.prepare_58(**base)


def write(path: Path, datasets: list[dict]) -> None:
    """Write the datasets to `path` (replacing it)."""
    import pyuff

    pyuff.UFF(str(path)).write_sets(datasets, mode="overwrite")
