"""mountopt: choose elastic machine mounts (vibration isolators) by optimisation.

Library entry points::

    import mountopt
    problem = mountopt.load_problem("problems/lathe.toml")
    result = mountopt.analyze(problem)
    print(result.to_json())
"""

from .analysis import AnalysisResult, analyze
from .model import InputError, load_problem
from .sweep import pareto_front, sweep

__all__ = ["AnalysisResult", "InputError", "analyze", "load_problem", "pareto_front", "sweep"]
__version__ = "0.1.0"
