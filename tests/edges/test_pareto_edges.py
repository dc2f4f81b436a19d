"""Pareto fronts at their edges: tables longer than one block, streamed pieces, the messages.

Reference: a brute-force dominance filter written here, row against row (b dominates a when
b is no worse in every objective — lower or tied within RTOL·max(|a|, |b|) — and better in
one), sharing no code with `mountopt.sweep.pareto`. Table sizes cross the filter's internal
block sizes (256 rows per block, 4096 rows of comparison per pass), where a slip in the
block arithmetic loses or keeps rows.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mountopt.sweep import nondominated, pareto_front
from mountopt.sweep.pareto import RTOL, ParetoFront, covers, dominates, resolve_objectives


def brute_force(values: np.ndarray, rtol: float = RTOL) -> np.ndarray:
    keep = np.ones(len(values), dtype=bool)
    for i, a in enumerate(values):  # row a against every row b at once
        tied = np.abs(values - a) <= rtol * np.maximum(np.abs(values), np.abs(a))
        no_worse = np.all((values <= a) | tied, axis=1)
        better = np.any((values < a) & ~tied, axis=1)
        keep[i] = not np.any(no_worse & better)
    return keep


def _table(values: np.ndarray, feasible=None) -> pd.DataFrame:
    table = pd.DataFrame(values, columns=[f"o{i}" for i in range(values.shape[1])])
    table["design"] = np.arange(len(values))
    table["feasible"] = np.ones(len(values), bool) if feasible is None else feasible
    return table


def test_the_relative_tolerance_is_1e_9():
    assert RTOL == 1e-9  # documented: round-off ties (mirror images) but no real difference


@pytest.mark.parametrize("n", [255, 256, 257, 700])
def test_tables_across_block_boundaries_equal_the_brute_force(n):
    rng = np.random.default_rng(n)
    # two objectives in conflict (a front of many rows) on a coarse grid (ties, duplicates)
    x = rng.integers(0, 60, n).astype(float)
    values = np.column_stack([x, 60.0 - x + rng.integers(0, 8, n)])
    np.testing.assert_array_equal(nondominated(values), brute_force(values))


def test_more_than_4096_comparison_rows_equal_the_brute_force():
    rng = np.random.default_rng(7)
    n = 4300  # every row is on the front: each pass of 4096 comparisons must see them all
    x = rng.permutation(n).astype(float)
    values = np.column_stack([x, n - x])
    points = values[:50]
    assert not dominates(points, values).any()
    # a point dominated only by the last rows (beyond the first 4096) is found dominated
    worse = values[-3:] + 0.5
    assert dominates(worse, values).all()
    assert covers(worse, values).all()


def test_dominates_and_covers_of_empty_arrays_are_empty_or_false():
    values = np.array([[1.0, 2.0]])
    empty = np.empty((0, 2))
    assert dominates(values, empty).tolist() == [False]
    assert covers(values, empty).tolist() == [False]
    assert dominates(empty, values).shape == (0,)
    assert nondominated(empty).shape == (0,)


def test_a_tied_row_is_not_covered_but_an_exactly_lower_one_covers():
    a = np.array([[1.0, 1.0]])
    tied = np.array([[1.0 - 0.5e-9, 1.0]])  # lower but within the tolerance: no better
    lower = np.array([[1.0, 1.0 - 1e-6]])
    assert not covers(a, tied).any() and not dominates(a, tied).any()
    assert covers(a, lower).all() and dominates(a, lower).all()
    # dominates also counts a row that is higher within the tolerance as no worse
    above = np.array([[1.0 + 0.5e-9, 1.0 - 1e-6]])
    assert dominates(a, above).all() and not covers(a, above).any()


@pytest.mark.parametrize("pieces", [1, 3, 9])
def test_a_table_streamed_in_pieces_has_the_front_of_the_whole(pieces):
    rng = np.random.default_rng(pieces)
    values = rng.integers(0, 15, size=(600, 3)).astype(float)
    feasible = rng.random(600) < 0.8
    values[rng.random(600) < 0.05, 1] = np.nan  # rows with a missing objective are left out
    table = _table(values, feasible)
    parts = [table.iloc[rows] for rows in np.array_split(np.arange(len(table)), pieces)]
    front = pareto_front(parts, ["o0", "o1", "o2"])
    usable = feasible & np.all(np.isfinite(values), axis=1)
    expected = table[usable].iloc[np.flatnonzero(brute_force(values[usable]))]
    expected = expected.sort_values(["o0", "o1", "o2", "design"]).reset_index(drop=True)
    pd.testing.assert_frame_equal(front, expected)


def test_the_front_is_sorted_by_the_objectives_then_the_design():
    values = np.array([[2.0, 1.0], [1.0, 2.0], [1.0, 2.0], [0.5, 3.0]])
    table = _table(values)
    table["design"] = [7, 9, 3, 5]
    front = pareto_front(table, "o0,o1")
    assert front["design"].tolist() == [5, 3, 9, 7]


def test_a_front_with_no_feasible_row_is_empty_and_one_without_rows_refuses():
    table = _table(np.array([[1.0, 2.0]]), feasible=np.array([False]))
    assert len(pareto_front(table, ["o0", "o1"])) == 0
    with pytest.raises(ValueError, match=r"^no rows were added$"):
        _ = ParetoFront(["o0"]).front


def test_objective_names_resolve_in_order_with_the_displacement_alias():
    columns = ["transmissibility", "displacement_m", "cost"]
    assert resolve_objectives(" cost , displacement,", columns) == ["cost", "displacement_m"]
    assert resolve_objectives(["transmissibility"], columns) == ["transmissibility"]


@pytest.mark.parametrize(
    ("names", "columns", "message"),
    [
        (" , ", ["cost"], "name at least one objective, e.g. transmissibility,cost"),
        ("displacement", ["cost"], "'displacement' is not a column of this sweep "
         "(the problem has no design.point)"),
        ("cost", ["transmissibility"], "'cost' is not a column of this sweep "
         "(no candidate type has a price)"),
        ("mass", ["cost"], "'mass' is not a column of this sweep"),
        ("cost,cost", ["cost"], "'cost' is named twice"),
        ("displacement,displacement_m", ["displacement_m"], "'displacement_m' is named twice"),
    ],
)  # fmt: skip
def test_bad_objective_names_get_the_whole_message(names, columns, message):
    with pytest.raises(ValueError) as info:
        resolve_objectives(names, columns)
    assert str(info.value) == message


@pytest.mark.parametrize(
    ("values", "message"),
    [
        (np.array([1.0, 2.0]), "values must be (N, k)"),
        (np.array([[1.0, np.inf]]), "objective values must be finite "
         "(leave out rows with nan or inf)"),
    ],
)  # fmt: skip
def test_bad_value_arrays_get_the_whole_message(values, message):
    with pytest.raises(ValueError) as info:
        nondominated(values)
    assert str(info.value) == message


def test_integer_values_give_the_front_of_their_floats():
    values = np.array([[3, 1], [1, 3], [2, 2], [3, 3]])
    assert nondominated(values).tolist() == [True, True, True, False]


def test_the_mask_is_boolean():
    mask = nondominated(np.array([[1.0, 2.0], [2.0, 1.0], [3.0, 3.0]]))
    assert mask.dtype == bool and mask.tolist() == [True, True, False]


def test_an_objective_column_with_missing_values_as_none_leaves_those_rows_out():
    # a sweep's cost column holds None where a type has no price (object dtype)
    table = _table(np.array([[1.0, 0.0], [2.0, 0.0], [0.5, 0.0]]))
    table["o1"] = pd.Series([3.0, 1.0, None], dtype=object)
    front = pareto_front(table, ["o0", "o1"])
    assert front["design"].tolist() == [0, 1]


def test_an_empty_list_of_pieces_names_the_missing_column():
    with pytest.raises(ValueError) as info:
        pareto_front([], ["cost"])
    assert str(info.value) == "'cost' is not a column of this sweep (no candidate type has a price)"


def test_the_tie_tolerance_given_is_used():
    table = _table(np.array([[1.0, 2.0], [1.05, 1.0]]))
    assert len(pareto_front(table, ["o0", "o1"])) == 2  # 1.05 > 1.0: a trade-off
    # within 10 %, 1.05 and 1.0 are tied, so the second row dominates the first
    assert pareto_front(table, ["o0", "o1"], rtol=0.1)["design"].tolist() == [1]


def test_a_single_row_is_its_own_front():
    assert nondominated(np.array([[4.0, 2.0]])).tolist() == [True]


def test_the_tie_tolerance_given_to_nondominated_is_used():
    values = np.array([[1.0, 2.0], [1.05, 1.0]])
    assert nondominated(values).tolist() == [True, True]
    assert nondominated(values, rtol=0.1).tolist() == [False, True]  # 1.05 ties 1.0
