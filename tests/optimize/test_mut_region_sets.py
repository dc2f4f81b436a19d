"""`optimize/regions._position_sets`: the position sets the region search screens (issue 19).

Its docstring promises the written positions clipped into the regions, the regions' centres,
then seeded random positions in the regions. Two mutants of the centre set (no set; the
upper corner instead of the midpoint) survived: no test looked at the sets themselves.
Reference: the plain formulas (clip, midpoint, box membership) written here, on regions
that are off-centre from the written positions, with one written position outside its
region. Exact comparisons: a clip and (a + b)/2 are single correctly rounded operations.
"""

from __future__ import annotations

import numpy as np

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.regions import POSITION_SAMPLES, _position_sets

from .small_problems import box_problem, catalog


def _space_with_regions():
    """The small box; M1 and M3 get boxes not centred on their written positions (M1's
    written position lies outside its box), M2 and M4 stay fixed."""
    data = box_problem().model_dump()
    for m in data["mounts"]:
        x, y, z = m["at"]
        if m["name"] == "M1":
            m["region"] = {"min": [x + 0.05, y - 0.02, z - 0.3], "max": [x + 0.25, y, z + 0.1]}
        if m["name"] == "M3":
            m["region"] = {"min": [x - 0.3, y, z - 0.05], "max": [x + 0.1, y, z + 0.15]}
    return design_space(load_problem_dict(data, catalog=catalog()))


def test_the_position_sets_are_clipped_written_then_centre_then_seeded_samples_inside():
    space = _space_with_regions()
    free = {m.name: m for m in space.mounts if m.region is not None}
    assert sorted(free) == ["M1", "M3"]
    sets = _position_sets(space, seed=3)
    assert len(sets) == 2 + POSITION_SAMPLES
    for positions in sets:
        assert sorted(positions) == ["M1", "M3"]  # only the mounts with regions
    for name, m in free.items():
        lo, hi = m.region
        assert np.array_equal(sets[0][name], np.clip(m.at, lo, hi))
        assert np.array_equal(sets[1][name], (lo + hi) / 2.0)
        for positions in sets[2:]:
            assert np.all(positions[name] >= lo) and np.all(positions[name] <= hi)
    assert not np.array_equal(sets[0]["M1"], free["M1"].at)  # it was outside: clipped
    # seeded: the same seed gives the same samples, another seed others
    again = _position_sets(space, seed=3)
    other = _position_sets(space, seed=4)
    for a, b, c in zip(sets[2:], again[2:], other[2:], strict=True):
        assert np.array_equal(a["M1"], b["M1"]) and np.array_equal(a["M3"], b["M3"])
        assert not np.array_equal(a["M1"], c["M1"])
