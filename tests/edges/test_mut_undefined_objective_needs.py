"""Every objective that a problem cannot define is refused by name, saying what it needs
(``optimize/objective.objective_values``; issue 19).

Survivors mutmut_107, _122 and _124: the messages of ``floor_force`` and ``cost`` changed, and
the ``decoupling`` entry's key renamed (a KeyError instead of the message), all passed, since
``edges/test_search_ranked.py`` asks only for the three objectives that need a design point
or a floor excitation. The problem-file loader refuses such a file; the search refuses the
objective when asked for directly, instead of ranking designs by nan.

Each case is the box of ``small_problems`` with the one datum removed that the objective
reads: the excitations (transmissibility, floor force), a price (cost), the mode shapes,
which are computed only when the problem asks for decoupling (decoupling).
"""

from __future__ import annotations

import pytest

from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space
from mountopt.optimize.discrete import search_types
from mountopt.optimize.evaluate import LayoutEvaluator

from ..optimize.small_problems import TYPES, box_problem, catalog


def _without_excitations():
    data = box_problem().model_dump()
    data["excitations"] = []
    data["design"]["objective"] = "cost"  # what the loader accepts without excitations
    return load_problem_dict(data, catalog=catalog())


def _without_a_price():
    types = dict(TYPES)
    k, b, r, _ = types["medium"]
    types["medium"] = (k, b, r, None)
    return box_problem(types=types)


CASES = {
    "transmissibility": (_without_excitations, "[operation] speed_range and a force or unbalance"),
    "floor_force": (_without_excitations, "[operation] speed_range and excitations"),
    "cost": (_without_a_price, "a price on every candidate"),
    "decoupling": (box_problem, "suspension modes"),
}


@pytest.mark.parametrize("objective", list(CASES))
def test_an_objective_the_problem_cannot_define_names_what_it_needs(objective):
    build, needs = CASES[objective]
    evaluator = LayoutEvaluator(design_space(build()))
    message = f"objective {objective!r} is undefined for this problem (it needs {needs})"
    with pytest.raises(ValueError) as caught:
        search_types(evaluator, objective=objective)
    assert str(caught.value) == message
