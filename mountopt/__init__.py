"""mountopt: choose elastic machine mounts (vibration isolators) by optimisation.

A machine is rigid bodies on elastic mounts; mountopt computes its modes, responses, static
loads and floor forces, and chooses each mount's catalogue type (and position) so that the
machine is isolated and the force to the floor is small. SI units throughout; y vertical.

Map of the library (every name below is ``mountopt.<name>``)
-------------------------------------------------------------

Problems and catalogues
    load_problem(path)            a problem file (TOML) → :class:`Problem`
    Problem.from_dict(data, base_dir=".")   the same from a dict; ``Problem.to_dict()`` back
    Problem.with_types({mount: type})       edited copies, each validated like a file:
    Problem.with_positions({mount: (x, y, z)})
    Problem.with_stiffness_scale({mount: factor})
    load_catalog(path_or_name)    a catalogue file, or a shipped one by name (``"es"``)
    shipped_catalogs()            the shipped catalogues, name → file
    Catalog                       mount types; may stand in a problem's ``catalogs`` list
    InputError                    every bad input: names the file and the field

Analysis
    analyze(problem)              → :class:`AnalysisResult`: modes, damped modes, static
                                  state, responses, isolation verdict, design checks;
                                  ``.to_dict()`` / ``.to_json()`` (the CLI's JSON),
                                  ``.plot(kind)`` → matplotlib Figure (``bode``, ``spectra``,
                                  ``force_ratio``, ``modes``, ``frequencies``,
                                  ``floor_response``, ``ked``)

Design
    solve(problem, robust=None, time_limit=None)  → :class:`SolveResult`: ``.status``
                                  (optimal / feasible / infeasible / time_limit),
                                  ``.objective``, ``.mounts``, ``.to_dict()`` (the CLI's JSON)
    sweep(problem)                every combination of the candidate types → DataFrame
    pareto_front(table, objectives)         the non-dominated feasible rows → DataFrame
    tolerance_study(problem, designs, tolerance, samples, seed)
                                  stiffness scatter per design → DataFrame with
                                  ``worst_objective`` and ``feasible_share``

Command line: ``mountopt analyze|solve|sweep|report|catalog ...`` (``mountopt --help``).
A worked study from Python: ``docs/api.md`` and the scripts in ``examples/``.

Examples
--------
>>> import mountopt
>>> problem = mountopt.load_problem("problems/lathe.toml")  # doctest: +SKIP
>>> result = mountopt.analyze(problem.with_types({"M1": "ES 4x50"}))  # doctest: +SKIP
>>> result.modes[0].frequency_hz  # doctest: +SKIP
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # for type checkers and IDEs; at run time the names load on first use
    from .analysis import AnalysisResult, analyze
    from .model import Catalog, InputError, Problem, load_problem
    from .model.loading import load_catalog
    from .model.shipped import shipped_catalogs
    from .optimize import SolveResult, solve
    from .sweep import pareto_front, sweep
    from .sweep.tolerance import tolerance_study

#: Where each public name lives: ``mountopt.<name>`` imports its module on first use (PEP 562),
#: so ``import mountopt`` (and the CLI, a subpackage) does not load scipy, pandas, CasADi …
#: for a command that needs none of them.
_LAZY = {
    "AnalysisResult": ".analysis",
    "analyze": ".analysis",
    "Catalog": ".model",
    "InputError": ".model",
    "Problem": ".model",
    "load_problem": ".model",
    "load_catalog": ".model.loading",
    "shipped_catalogs": ".model.shipped",
    "SolveResult": ".optimize",
    "solve": ".optimize",
    "pareto_front": ".sweep",
    "sweep": ".sweep",
    "tolerance_study": ".sweep.tolerance",
}

__all__ = [
    "AnalysisResult",
    "Catalog",
    "InputError",
    "Problem",
    "SolveResult",
    "analyze",
    "load_catalog",
    "load_problem",
    "pareto_front",
    "shipped_catalogs",
    "solve",
    "sweep",
    "tolerance_study",
]
__version__ = "0.1.0"


def __getattr__(name: str):
    """Import a public name's module on first access and keep the name (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'mountopt' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


class _Package(types.ModuleType):
    """``mountopt`` itself: the import system binds a subpackage to its parent's attribute
    when it is first imported, and ``mountopt.sweep`` is both a subpackage and the public
    function. The function wins, as it did when ``__init__`` imported it eagerly."""

    def __setattr__(self, name: str, value: object) -> None:
        if name in _LAZY and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
