"""``mountopt.batch``: the batched evaluation engine behind ``solve``, ``sweep`` and the
tolerance studies (pure numpy; no files, CLI or CasADi).

Entry point: :class:`BatchEvaluator` (``BatchEvaluator(space, positions)``), one per layout.

- ``screen(groups, scale=None, frequencies=True)`` → :class:`Evaluation`: natural
  frequencies (batched ``eigvalsh`` of the whitened stiffness; frequency-dependent mounts at
  each mode's own frequency; stiff joints condensed as ``analyze`` condenses them), static
  loads and compressions (batched solve; secant iteration for curve types), tilt,
  isolation/load/deflection/tilt/decoupling flags, and the operating-point stiffness. With
  ``frequencies=False`` the isolation flag comes from Sylvester's law of inertia where that is
  proven (``inertia``), and no frequencies are returned.
- ``responses(groups | screen=..., method="auto", speeds=None)`` → (T, displacement): the
  DESIGN §5 floor-force objective over the 101 running speeds by the fastest exact method
  (compiled verified L D Lᵀ solve with numba; else the real modal sum with pole pairs, or the
  batched direct solve with loss factors; direct with per-speed table values for frequency
  tables). ``speeds`` restricts the max to a subset of the 101
  (a lower bound of the full objective).
- ``floor_responses(groups | screen=...)`` → (motion transmissibility, floor motion).
- ``robust_screen`` / ``feasible_share``: tolerance box (``mountopt.batch.tolerance``).
- ``stiffness_bounds()`` → per-candidate (lower, upper) dynamic stiffness for Loewner bounds;
  ``exact_corners`` tells whether the tolerance corners bound every frequency.

Modules: ``layout`` (whitened bases, :func:`contract`), ``candidates`` (catalogue tables),
``statics``, ``modes``, ``condensed`` (stiff joints), ``inertia`` (the isolation verdict by
L D Lᵀ counts), ``responses`` (:class:`ResponseKernel`), ``compiled`` (numba kernel),
``tolerance``, ``engine``.
"""

from .candidates import CandidateTables, per_mount
from .engine import SPEED_POINTS, BatchEvaluator, Evaluation
from .layout import WhitenedLayout, contract
from .responses import ResponseKernel
from .statics import StaticState, static_state

__all__ = [
    "SPEED_POINTS",
    "BatchEvaluator",
    "CandidateTables",
    "Evaluation",
    "ResponseKernel",
    "StaticState",
    "WhitenedLayout",
    "contract",
    "per_mount",
    "static_state",
]
