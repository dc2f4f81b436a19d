"""Confidence intervals on mutation scores estimated from seeded random samples.

A module too large to run in full is scored on a simple random sample of its mutants (drawn
without replacement, ``mutate.py --sample``). The sample's score k / m (k killed of the m
non-equivalent mutants in the sample) estimates the module's score, the share of its
non-equivalent mutants that the selected tests kill. Under simple random sampling the
non-equivalent mutants of the sample are a simple random sample of the module's
non-equivalent mutants, so k is hypergeometric; the binomial intervals below ignore the finite
population correction, which only widens them (conservative).

- Per module: the **Wilson score interval** (Wilson 1927; method 3 of Newcombe 1998, without
  continuity correction), 95 %.
- Pooled over modules: the stratified estimate (each module weighted by its estimated number
  of non-equivalent mutants) with the Wilson interval at the effective sample size
  n_eff = p (1 − p) / Var(p) (Kish's design effect; Korn & Graubard 1998 use it with
  Clopper–Pearson), Var with the finite population correction, so a fully run module adds no
  variance; n_eff is capped at the number of judged mutants, as Korn & Graubard do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: The 0.975 quantile of the standard normal distribution (two-sided 95 %).
Z95 = 1.959963984540054


def wilson(k: float, n: float, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Parameters
    ----------
    k : float
        Successes (killed mutants); a real number is allowed for an effective count.
    n : float
        Trials (judged, non-equivalent mutants), > 0.
    z : float, optional
        Normal quantile of the two-sided level (default 95 %).

    Returns
    -------
    tuple of float
        (lower, upper), within [0, 1].
    """
    if n <= 0:
        raise ValueError(f"wilson: n must be positive, got {n}")
    if not 0 <= k <= n:
        raise ValueError(f"wilson: k must lie in [0, n], got k={k}, n={n}")
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class Stratum:
    """One module's sample.

    Attributes
    ----------
    mutants : int
        Mutants of the module (N).
    sampled : int
        Mutants of the random sample with a verdict (n ≤ N).
    equivalent : int
        Of those, survivors listed as equivalent (e).
    killed : int
        Of those, killed (k).
    """

    mutants: int
    sampled: int
    equivalent: int
    killed: int

    @property
    def judged(self) -> int:
        """Non-equivalent mutants of the sample (m = n − e)."""
        return self.sampled - self.equivalent

    @property
    def weight(self) -> float:
        """Estimated non-equivalent mutants of the module, N · m / n."""
        return self.mutants * self.judged / self.sampled if self.sampled else 0.0


def pooled(strata: list[Stratum], z: float = Z95) -> tuple[float, float, float]:
    """Stratified score over modules and its interval.

    Parameters
    ----------
    strata : list of Stratum
        One per module; those with no judged mutant are left out.
    z : float, optional
        Normal quantile of the two-sided level (default 95 %).

    Returns
    -------
    tuple of float
        (estimate, lower, upper) of the share of non-equivalent mutants killed over all the
        modules' mutants; lower = upper = estimate when every module was run in full.
    """
    used = [s for s in strata if s.judged > 0]
    if not used:
        raise ValueError("pooled: no module has a judged mutant")
    total = sum(s.weight for s in used)
    # a weighted mean of shares in [0, 1]; rounding may leave it an ulp outside
    p = min(1.0, max(0.0, sum(s.weight * s.killed / s.judged for s in used) / total))
    var = 0.0
    for s in used:
        share = s.killed / s.judged
        fpc = max(0.0, 1.0 - s.sampled / s.mutants)
        var += (s.weight / total) ** 2 * share * (1 - share) / s.judged * fpc
    if all(s.sampled == s.mutants for s in used):
        return p, p, p  # every mutant run: the score is exact
    cap = sum(s.judged for s in used)
    n_eff = cap if var == 0.0 else min(cap, p * (1 - p) / var)
    lower, upper = wilson(p * n_eff, n_eff, z) if n_eff > 0 else (p, p)
    return p, lower, upper
