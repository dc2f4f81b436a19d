"""An element refuses a non-finite value of each of its vectors by name, and stores every
vector as three floats (``dynamics/elements._vector3``; issue 19).

Survivor mutmut_11 replaced the message "<name> must be finite" by None: no test gave an
element a nan or an infinity (the loader refuses them first, naming the file). The message is
what a library user building an ``ElasticElement`` reads. Reference: the field names of the
dataclass, which the message must carry.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.dynamics.elements import ElasticElement

FIELDS = (
    "position",
    "stiffness",
    "damping",
    "rotational_stiffness",
    "rotational_damping",
    "loss_factor",
    "rotational_loss_factor",
)


@pytest.mark.parametrize("field", FIELDS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_non_finite_value_is_refused_naming_its_field(field, bad):
    values = {"position": [0.0, 0.0, 0.0], "stiffness": [1e5, 1e5, 1e5]}
    values[field] = [1.0, bad, 0.0]
    with pytest.raises(ValueError) as caught:
        ElasticElement("e", 0, None, **values)
    assert str(caught.value) == f"{field} must be finite"


def test_integer_vectors_are_stored_as_three_floats():
    element = ElasticElement("e", 0, None, position=[0, 1, 2], stiffness=[1, 2, 3])
    for field in FIELDS:
        value = getattr(element, field)
        assert value.shape == (3,) and value.dtype == np.float64, field
    np.testing.assert_array_equal(element.stiffness, [1.0, 2.0, 3.0])
