"""Fuzz targets of issue 15: degenerate models, and faults between a sweep and its resume.

- ``degenerate_model``: a box on mounts whose free motions are known by construction (four
  mounts in a plane: none; three on a line: the rotation about it; one point: three rotations;
  no stiffness along one axis: that translation), every stiffness 10^U(−2, 12) N/m drawn per
  mount and axis, mass 10^U(−2, 12) kg, inertia 10^U(−9, 12) kg m², the band starting at
  0 Hz. Must hold: ``analyze`` returns (no exception), exactly the constructed number of
  modes is free and named in the warnings, the 0 Hz response is null (nan) exactly when a
  motion is free, and every other response is finite.
- ``resume_fault``: the 81-design box sweep interrupted after k chunks, then one fault on
  the folder (a flipped byte anywhere in a chunk, a truncated or emptied chunk, a chunk
  deleted, its checksum line deleted or damaged, garbage appended to the journal, a
  half-written temporary left behind), then ``--resume``. Must hold: the final table equals
  the uninterrupted sweep exactly and the folder is gone.
"""

from __future__ import annotations

import shutil
from functools import lru_cache
from typing import Any

import numpy as np
from hypothesis import strategies as st

from .properties import Workspace, _record

__all__ = ["degenerate_models", "resume_faults", "run_degenerate_model", "run_resume_fault"]

KINDS = {
    # kind: (mount points, zero stiffness axis or None, free motions)
    "plane": ([(-0.5, 0.0, -0.4), (0.6, 0.0, -0.3), (0.4, 0.0, 0.5), (-0.45, 0.0, 0.35)], None, 0),
    "line": ([(-0.5, 0.0, -0.25), (0.1, 0.0, 0.05), (0.7, 0.0, 0.35)], None, 1),
    "point": ([(0.1, 0.0, -0.2)], None, 3),
    "no_x": ([(-0.5, 0.0, -0.4), (0.6, 0.0, -0.3), (0.4, 0.0, 0.5)], 0, 1),
}
DECADE = st.floats(min_value=-2.0, max_value=12.0, allow_nan=False)


def degenerate_models() -> st.SearchStrategy[Any]:
    """(kind, stiffness decades per mount and axis, mass decade, inertia decade)."""
    return st.tuples(
        st.sampled_from(sorted(KINDS)),
        st.lists(DECADE, min_size=12, max_size=12),
        DECADE,
        st.floats(min_value=-9.0, max_value=12.0, allow_nan=False),
    )


def run_degenerate_model(ws: Workspace, example: Any) -> str:
    from mountopt import analyze
    from mountopt.model.loading import load_problem_dict

    kind, decades, mass_decade, inertia_decade = example
    points, zero_axis, expected = KINDS[kind]
    mounts = []
    for i, p in enumerate(points):
        k = [10.0 ** decades[3 * i + a] for a in range(3)]
        if zero_axis is not None:
            k[zero_axis] = 0.0
        mounts.append(
            {"name": f"M{i}", "body": "box", "at": list(p), "stiffness": k, "damping": [1.0] * 3}
        )
    inertia = 10.0**inertia_decade
    problem = load_problem_dict(
        {
            "name": "degenerate",
            "bodies": [
                {
                    "name": "box",
                    "mass": 10.0**mass_decade,
                    "cog": [0.1, 0.3, 0.05],
                    "inertia": [[inertia, 0, 0], [0, 1.3 * inertia, 0], [0, 0, 0.8 * inertia]],
                }
            ],
            "mounts": mounts,
            "analysis": {"band": [0.0, 30.0], "points": 7},
            "excitations": [
                {
                    "name": "f",
                    "body": "box",
                    "at": [0.2, 0.4, 0.1],
                    "direction": [0.2, 1.0, 0.1],
                    "amplitude": 10.0,
                }
            ],
        }
    )
    result = analyze(problem)
    free = [m for m in result.modes if m.free]
    assert len(free) == expected, (kind, len(free), expected)
    named = [w for w in result.warnings if w.startswith("under-supported")]
    assert len(named) == expected, result.warnings
    y = np.array(result.responses[0].mounts[0].displacement_m["y"], dtype=float)
    assert np.isnan(y[0]) == (expected > 0), y[0]
    assert np.all(np.isfinite(y[1:])), y
    return _record("degenerate_model", f"{expected} free")


FAULTS = (
    "flip_byte",
    "truncate",
    "empty",
    "delete_chunk",
    "delete_checksum",
    "damage_checksum",
    "garbage_journal",
    "temporary",
)


def resume_faults() -> st.SearchStrategy[Any]:
    """(chunk size, chunks before the interrupt, fault, which chunk, where in it)."""
    return st.tuples(
        st.sampled_from((7, 10, 16, 27)),
        st.integers(min_value=1, max_value=3),
        st.sampled_from(FAULTS),
        st.integers(min_value=0, max_value=2),
        st.floats(min_value=0.0, max_value=1.0, allow_nan=False),
    )


@lru_cache(maxsize=8)
def _reference(chunk: int):
    """The uninterrupted sweep with the same chunks (batched round-off depends on them)."""
    import mountopt

    from ..optimize.small_problems import box_problem
    from ..sweep.test_store import _plain

    return box_problem(), _plain(mountopt.sweep(box_problem(), chunk=chunk))


def run_resume_fault(ws: Workspace, example: Any) -> str:
    import pandas as pd

    import mountopt
    from mountopt.sweep import SweepInterrupted
    from mountopt.sweep.store import CHECKSUMS, parts_dir

    from ..sweep.test_store import _interrupt_after, _plain

    chunk, kept, fault, which, where = example
    problem, reference = _reference(chunk)
    folder = ws.folder("sweeps")
    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir()
    out = folder / "box.parquet"
    try:
        mountopt.sweep(problem, out=out, chunk=chunk, progress=_interrupt_after(kept))
    except SweepInterrupted:
        pass
    parts = parts_dir(out)
    chunks = sorted(parts.glob("chunk-*.parquet"))
    target = chunks[min(which, len(chunks) - 1)]
    data = target.read_bytes()
    journal = parts / CHECKSUMS
    if fault == "flip_byte":
        damaged = bytearray(data)
        damaged[int(where * (len(data) - 1))] ^= 0xA5
        target.write_bytes(bytes(damaged))
    elif fault == "truncate":
        target.write_bytes(data[: int(where * (len(data) - 1))])
    elif fault == "empty":
        target.write_bytes(b"")
    elif fault == "delete_chunk":
        target.unlink()
    elif fault == "delete_checksum":
        lines = journal.read_text().splitlines(keepends=True)
        journal.write_text("".join(line for line in lines if target.name not in line))
    elif fault == "damage_checksum":
        text = journal.read_text()
        journal.write_text(text.replace(f"  {target.name}", f"x {target.name}", 1))
    elif fault == "garbage_journal":
        with open(journal, "ab") as fh:
            fh.write(b"\x00\xffnot a checksum")  # a torn last line
    elif fault == "temporary":
        (parts / f".{target.name}.tmp-999").write_bytes(data[: len(data) // 2])
    table = mountopt.sweep(problem, out=out, resume=True)
    pd.testing.assert_frame_equal(_plain(table), reference, check_exact=True)
    pd.testing.assert_frame_equal(_plain(pd.read_parquet(out)), reference, check_exact=True)
    assert not parts.exists()
    return _record("resume_fault", fault)
