"""Two refusals read whole (issue 19): a harmonic excitation given more or less than one
amplitude source, and a sweep asked to evaluate a free tilt.

Survivors ``dynamics/excitation.HarmonicExcitation.__post_init__`` mutmut_11 and
``optimize/space._check_excitations`` mutmut_2 changed these messages; the loader refuses the
first before the kernel sees it, and ``excitations/test_sweep_running.py`` (outside the
mutation selection) matches only the second's first words. Reference: the messages as
docs/problem-file.md and docs/cli.md state the rules (one of `amplitude`, `table`,
`mass_radius`; `sweep` evaluates fixed angles, `solve` chooses free ones).
"""

from __future__ import annotations

import numpy as np
import pytest

import mountopt
from mountopt.dynamics.excitation import HarmonicExcitation
from mountopt.model.loading import load_problem_dict

from ..batch.cases import catalog
from ..excitations.test_engine_running import running_box

SOURCES = {
    "amplitude": 10.0,
    "table": (np.array([5.0, 50.0]), np.array([1.0, 2.0])),
    "mass_radius": 1e-4,
}


@pytest.mark.parametrize(
    "given", [(), ("amplitude", "table"), ("amplitude", "mass_radius"), ("table", "mass_radius")]
)
def test_an_excitation_needs_exactly_one_amplitude_source(given):
    with pytest.raises(ValueError) as caught:
        HarmonicExcitation(
            "e",
            "force",
            0,
            np.zeros(3),
            np.array([0.0, 1.0, 0.0]),
            **{k: SOURCES[k] for k in given},
        )
    assert str(caught.value) == "give exactly one of amplitude, table and mass_radius"


def test_each_single_source_is_accepted_for_its_kind():
    for key, value in SOURCES.items():
        kind = "unbalance" if key == "mass_radius" else "force"  # mass_radius: unbalances only
        HarmonicExcitation("e", kind, 0, np.zeros(3), np.array([0.0, 1.0, 0.0]), **{key: value})


def test_a_sweep_over_a_free_tilt_is_refused_with_what_to_do():
    data = running_box("linear").model_dump()
    data["mounts"][0]["tilt"] = {"axis": [1.0, 0.0, 0.0], "min": 0.0, "max": 0.5}
    problem = load_problem_dict(data, catalog=catalog("linear"))
    with pytest.raises(NotImplementedError) as caught:
        mountopt.sweep(problem, limit=4)
    assert str(caught.value) == (
        "a free tilt on mount 'M1': sweep evaluates fixed angles (give tilt.angle without "
        "min/max/angles, one sweep per angle), solve chooses free angles"
    )
