"""Batch catalogue sweeps: every combination of the mounts' candidate types, one row each.

``mountopt.sweep(problem, out=...)`` (:func:`mountopt.sweep.api.sweep`) evaluates the design
space chunk by chunk with the batched engine (:class:`mountopt.batch.BatchEvaluator`: screen
and responses) — in-process, on a local process pool or
on a Dask cluster (:mod:`mountopt.sweep.executors`), writing resumable chunk files that are
assembled atomically into a CSV or Parquet file (:mod:`mountopt.sweep.store`). Pareto fronts
(:mod:`mountopt.sweep.pareto`) and stiffness-tolerance studies (:mod:`mountopt.sweep.robust`)
work on the resulting table. pandas, pyarrow and dask are imported only when used.
"""

from .api import SweepInterrupted, SweepRun, run_sweep, sweep
from .pareto import nondominated, pareto_front
from .robust import robustness

__all__ = [
    "SweepInterrupted",
    "SweepRun",
    "nondominated",
    "pareto_front",
    "robustness",
    "run_sweep",
    "sweep",
]
