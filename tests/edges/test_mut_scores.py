"""The confidence intervals of the sampled mutation scores (``tests/mutation/scores.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import binomtest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mutation"))
from scores import Stratum, pooled, wilson

# Newcombe (1998), "Two-sided confidence intervals for the single proportion: comparison of
# seven methods", Stat. Med. 17:857-872, Table II, method 3 (Wilson score, no continuity
# correction), printed to 4 decimals.
NEWCOMBE = [
    (81, 263, 0.2553, 0.3662),
    (15, 148, 0.0624, 0.1605),
    (0, 20, 0.0000, 0.1611),
    (1, 29, 0.0061, 0.1718),
]


@pytest.mark.parametrize(("k", "n", "low", "high"), NEWCOMBE)
def test_wilson_interval_equals_newcombes_published_values(k, n, low, high):
    lo, hi = wilson(k, n)
    # the table is rounded to 4 decimals: half a unit of the last place
    assert lo == pytest.approx(low, abs=5e-5)
    assert hi == pytest.approx(high, abs=5e-5)


def test_wilson_interval_equals_scipys_on_random_counts():
    rng = np.random.default_rng(19)
    for _ in range(2000):
        n = int(rng.integers(1, 400))
        k = int(rng.integers(0, n + 1))
        ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        lo, hi = wilson(k, n)
        # the same closed form evaluated in another order: a few ulps
        assert lo == pytest.approx(ref.low, abs=1e-12)
        assert hi == pytest.approx(ref.high, abs=1e-12)


def test_wilson_refuses_counts_outside_the_trials():
    with pytest.raises(ValueError, match="n must be positive"):
        wilson(0, 0)
    with pytest.raises(ValueError, match="k must lie in"):
        wilson(5, 4)


def test_one_sampled_module_pools_to_its_own_wilson_interval():
    # N = 500, n = 40 sampled, 4 equivalent, 33 of the 36 others killed
    p, lo, hi = pooled([Stratum(mutants=500, sampled=40, equivalent=4, killed=33)])
    assert p == pytest.approx(33 / 36, rel=1e-15)
    assert (lo, hi) == pytest.approx(wilson(33, 36), rel=1e-15)


def test_fully_run_modules_pool_to_an_exact_score_weighted_by_their_non_equivalent_mutants():
    strata = [Stratum(100, 100, 10, 81), Stratum(50, 50, 0, 50)]
    p, lo, hi = pooled(strata)
    # (81 + 50) killed of (90 + 50) non-equivalent: the plain ratio, no interval
    assert p == lo == hi == pytest.approx(131 / 140, rel=1e-15)


def test_a_fully_run_module_adds_no_width_to_a_sampled_one():
    sampled = Stratum(400, 30, 0, 27)
    full = Stratum(400, 400, 0, 360)  # the same score, 0.9, known exactly
    _, lo1, hi1 = pooled([sampled])
    _, lo2, hi2 = pooled([sampled, full])
    assert hi2 - lo2 < hi1 - lo1


def test_pooled_interval_covers_the_true_score_at_least_93_percent_of_the_time():
    """Seeded simulation: random modules with known kill counts, sampled without
    replacement as mutate.py does; the 95 % interval must contain the true pooled score.
    Wilson's coverage oscillates around the nominal level; with 1,500 draws the binomial
    standard error of a 95 % coverage is 0.6 %, so 93 % is 3 standard errors below it."""
    rng = np.random.default_rng(2026)
    hits = 0
    draws = 1500
    for _ in range(draws):
        strata, killed_total, judged_total = [], 0, 0
        for _ in range(int(rng.integers(2, 7))):
            size = int(rng.integers(80, 1200))
            eq = int(rng.integers(0, size // 10))
            kill = int(rng.integers(int(0.75 * (size - eq)), size - eq + 1))
            labels = np.array([0] * eq + [1] * kill + [2] * (size - eq - kill))
            n = int(rng.integers(15, 60))
            pick = rng.choice(labels, size=n, replace=False)
            strata.append(Stratum(size, n, int(np.sum(pick == 0)), int(np.sum(pick == 1))))
            killed_total += kill
            judged_total += size - eq
        _, lo, hi = pooled(strata)
        hits += lo <= killed_total / judged_total <= hi
    assert hits / draws >= 0.93
