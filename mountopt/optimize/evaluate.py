"""Batched evaluation of type assignments: the engine lives in :mod:`mountopt.batch`.

``LayoutEvaluator`` is :class:`mountopt.batch.BatchEvaluator` under the name the search uses.
"""

from ..batch import SPEED_POINTS, BatchEvaluator, Evaluation

LayoutEvaluator = BatchEvaluator

__all__ = ["SPEED_POINTS", "Evaluation", "LayoutEvaluator"]
