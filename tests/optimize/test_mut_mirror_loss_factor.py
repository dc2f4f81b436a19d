"""The written type of a mount is not read by the search, which takes every loss factor from
the candidate types; so the mirror test (``optimize/symmetry._candidates_map``) compares the
candidates' values and not the written types (issue 19: the written type's loss-factor line,
whose mutant ``x__invariant__mutmut_53`` survived, was removed for this reason).

These tests pin the fact that design rests on, against references that share no code
with the search: the catalogue's own numbers and the kernel's enumeration of all 81 designs
(``reference.py``)."""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space, solve
from mountopt.optimize.evaluate import LayoutEvaluator

from .reference import optimal_designs
from .small_problems import TYPES, symmetric_data

#: Loss factors of soft, medium, hard [-]: distinct, so a written type changes the model.
ETA = {"soft": 0.1, "medium": 0.2, "hard": 0.3}


def _catalog(eta=ETA) -> Catalog:
    entries = [
        {
            "name": n,
            "stiffness": k,
            "loss_factor": [eta[n]] * 3,
            "load_range": r,
            "price": p,
            "source": "test",
        }
        for n, (k, _, r, p) in TYPES.items()
    ]
    return Catalog.from_data([("test.toml", {"family": "T", "types": entries})])


def _problems(eta=ETA):
    """The x/z-symmetric machine, as given and with M1 (x, z > 0) written as "medium"."""
    plain = symmetric_data()
    written = copy.deepcopy(plain)
    written["mounts"][0]["type"] = "medium"
    return [load_problem_dict(d, catalog=_catalog(eta)) for d in (plain, written)]


def _all_designs(space) -> np.ndarray:
    return np.array(list(itertools.product(*(range(n) for n in space.group_sizes))))


def test_the_search_reads_mount_loss_factors_from_the_candidates_not_the_written_type():
    plain, written = _problems()
    evaluators = [LayoutEvaluator(design_space(p)) for p in (plain, written)]
    # The written type does reach the model (what the loss-factor line compares) …
    assert evaluators[1].model.elements[0].loss_factor[0] == ETA["medium"]
    assert evaluators[0].model.elements[0].loss_factor[0] == ETA["soft"]
    # … but the candidates' loss factors are the catalogue's, whatever is written.
    for ev in evaluators:
        names = [[c.name for c in m.candidates] for m in ev.space.mounts]
        expected = [[[ETA[n]] * 6 for n in row] for row in names]
        assert np.array_equal(ev.candidates.eta, expected)
    designs = _all_designs(evaluators[0].space)
    t_plain, x_plain = evaluators[0].responses(designs)
    t_written, x_written = evaluators[1].responses(designs)
    # Exact: the same arrays enter the same arithmetic when the written type is unread (the
    # displacement is nan throughout: the problem has no design point).
    assert np.array_equal(t_plain, t_written)
    assert np.array_equal(x_plain, x_written, equal_nan=True)
    # The comparison can see a loss factor: other catalogue values change T.
    other = LayoutEvaluator(design_space(_problems({n: 0.5 for n in ETA})[0]))
    assert not np.allclose(other.responses(designs)[0], t_plain, rtol=1e-6)


def test_a_written_type_on_one_side_of_the_mirror_leaves_the_optimum_equal_to_enumeration():
    _, written = _problems()
    value, designs = optimal_designs(written)
    result = solve(written)
    assert result.status == "optimal"
    # 1e-9: the engine's and the kernel's sums of the same response, per speed.
    assert result.objective == pytest.approx(value, rel=1e-9)
    assert {m.name: m.type for m in result.mounts} in designs
