"""The search's bookkeeping: violation counts and the diagnosis with several workers.

- ``DiscreteResult.violations``: per constraint, the number of screened designs violating it
  (its docstring). With bounds and symmetry off every one of the box's 81 designs is
  screened, in batches of a few nodes, so the counts must equal the plain enumeration's
  (``plain_reference``, no mountopt code); integers, so exactly.
- ``search_types(diagnose=True)`` runs in this process whatever ``workers`` says (the
  closest designs and the blocking constraints are gathered by the serial search), so a
  diagnosis asked with 2 workers equals the one with 1.
"""

from __future__ import annotations

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from .plain_reference import BoxCase, every_design
from .small_problems import box_problem, catalog


def test_violation_counts_over_every_design_equal_the_plain_enumeration():
    plain = every_design(BoxCase())
    isolation = sum(not d.isolation_ok for d in plain)
    load = sum(not d.load_ok for d in plain)
    assert 0 < isolation < len(plain) and 0 < load < len(plain)  # both discriminate
    evaluator = LayoutEvaluator(design_space(box_problem()))
    result = search_types(evaluator, batch=2, use_bounds=False, use_symmetry=False)
    assert result.evaluated == len(plain) == 81  # every design screened
    assert result.violations["isolation"] == isolation
    assert result.violations["load range"] == load


def test_a_diagnosis_asked_with_two_workers_equals_the_one_with_one():
    # a transmissibility bound no design meets (bounds off, so every design is screened and
    # diagnosed): infeasible, and the diagnosis records the best value reached under it
    data = box_problem().model_dump()
    data["design"]["max_transmissibility"] = 1e-6
    evaluator = LayoutEvaluator(design_space(load_problem_dict(data, catalog=catalog())))
    one = search_types(evaluator, batch=2, use_bounds=False, diagnose=True, workers=1)
    two = search_types(evaluator, batch=2, use_bounds=False, diagnose=True, workers=2)
    assert one.best is None and one.blocking  # the diagnosis has something to say
    assert two.blocking.keys() == one.blocking.keys()
    assert repr(two.blocking) == repr(one.blocking)  # the same designs and values, exactly
    assert two.violations == one.violations and two.counts == one.counts
