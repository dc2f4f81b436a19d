"""A problem built from data, not read from a file, is named ``<problem>`` in the refusals of
the search, as in the loader's (``model.edit.label_of``, now the one place that names a
problem; issue 19).

Survivor ``optimize/space.design_space`` mutmut_3 labelled every refusal with
``str(problem.path)``, so a problem without a file was named "None": no test refused a
problem built in Python. The same label was computed in five modules; they all call
``label_of`` now. Reference: the message format of ``InputError`` ("<file>: <field>: …").
"""

from __future__ import annotations

import pytest

from mountopt.model import InputError
from mountopt.model.loading import load_problem_dict
from mountopt.optimize import design_space

from ..optimize.small_problems import box_problem, catalog


def test_a_problem_from_data_is_named_problem_in_the_searchs_refusal():
    data = box_problem(pairs=[("M1", "M3")]).model_dump()
    data["mounts"][2]["types"] = ["soft", "medium"]  # M3 no longer offers M1's types
    problem = load_problem_dict(data, catalog=catalog())
    assert problem.path is None
    with pytest.raises(InputError) as caught:
        design_space(problem)
    assert caught.value.file == "<problem>"
    assert str(caught.value).startswith("<problem>: design.pairs[0]: mounts 'M1' and 'M3' must ")
