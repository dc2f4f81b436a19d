"""The kernel's assembly in CasADi, as functions of the design variables.

Importing this package imports CasADi (a large wheel): only the optimisation steps that need
derivatives import it, never ``mountopt`` itself.
"""

from .model import SymbolicMounts
from .running import RunningProgram

__all__ = ["RunningProgram", "SymbolicMounts"]
