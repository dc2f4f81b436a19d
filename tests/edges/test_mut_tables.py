"""Frequency tables built from integer rows (TOML integers, ``dynamics/frequency_dependent``).

A problem file may give a table's columns as integers (``damping = [[300, 300, 300], …]``);
the table must hold them as floats, as the documented arrays are, so that an in-place
update or a dtype-dependent caller sees the same numbers as for float rows. Written for
issue 19 (a mutant dropping ``dtype=float`` of the given columns survived).
"""

from __future__ import annotations

import numpy as np

from mountopt.dynamics.frequency_dependent import PropertyTable


def test_integer_rows_are_stored_and_interpolated_as_floats():
    f = [10, 50, 200]
    k = [[100000, 100000, 200000], [120000, 120000, 260000], [150000, 150000, 330000]]
    eta = [[0, 0, 0], [1, 1, 1], [0, 0, 1]]  # integer loss factors, unrealistic but valid
    b = [[300, 300, 300], [250, 250, 250], [200, 200, 200]]
    ints = PropertyTable.from_rows(f, k, loss_factor=eta, damping=b)
    floats = PropertyTable.from_rows(
        np.array(f, float), np.array(k, float), np.array(eta, float), np.array(b, float)
    )
    for name in ("frequency_hz", "stiffness", "loss_factor", "damping"):
        assert getattr(ints, name).dtype == np.float64, name
        np.testing.assert_array_equal(getattr(ints, name), getattr(floats, name))
    at = [12.5, 75.0, 199.0]
    for got, want in zip(ints.at(at), floats.at(at), strict=True):
        np.testing.assert_array_equal(got, want)


def test_between_the_last_two_points_the_table_follows_its_interpolant_and_beyond_it_stays():
    # scipy's PCHIP through the same points is the reference between the points; outside,
    # the table holds its end values (DESIGN: tables are not extrapolated).
    from scipy.interpolate import PchipInterpolator

    f = np.array([10.0, 50.0, 200.0])
    k = np.array([[1e5, 1e5, 2e5], [1.2e5, 1.2e5, 2.6e5], [1.5e5, 1.5e5, 3.3e5]])
    table = PropertyTable.from_rows(f, k)
    ref = PchipInterpolator(f, k, axis=0)
    inside = np.array([60.0, 120.0, 199.0])
    # the same interpolant on the same points: a few ulps
    np.testing.assert_allclose(table.at(inside)[0], ref(inside), rtol=1e-14)
    np.testing.assert_allclose(table.at([5.0, 400.0])[0], k[[0, -1]], rtol=1e-14)
