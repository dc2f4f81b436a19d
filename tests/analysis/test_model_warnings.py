"""One function gives the model's warnings to every command (issue 15 follow-up, item 7).

``analyze`` carries the plausibility and free-motion warnings in its result; ``solve`` and
``sweep`` print them on stderr through ``cli.app.layout_warnings``, which calls
:func:`mountopt.analysis.support.model_warnings`. The lines must be the same words in the
same order: a command that forgot one kind (plausibility was missing from solve and sweep)
fails here.
"""

from __future__ import annotations

import mountopt
from mountopt.analysis.support import model_warnings
from mountopt.cli.app import layout_warnings
from mountopt.model.loading import load_problem_dict

from ..edges.machines import machine_dict


def _odd_problem():
    # speeds that look like rpm (plausibility), and three mounts on one line (a free motion)
    mounts = (
        ("A", (-0.6, 0.0, -0.3), None, (3e5, 9e5, 4e5)),
        ("B", (0.0, 0.0, 0.0), None, (3e5, 9e5, 4e5)),
        ("C", (0.6, 0.0, 0.3), None, (3e5, 9e5, 4e5)),
    )
    data = machine_dict(speed_range=(1500.0, 3000.0), mounts=mounts)
    data["bodies"][0]["cog"] = [0.0, 0.62, 0.0]  # on the line's vertical: gravity carried
    return load_problem_dict(data)


def test_model_warnings_name_both_kinds_in_the_order_analyze_gives_them():
    problem = _odd_problem()
    lines = model_warnings(problem)
    assert any("revolutions per minute" in w for w in lines)
    assert any(w.startswith("under-supported:") for w in lines)
    result = mountopt.analyze(problem)
    shown = [w for w in result.warnings if w in lines]
    assert shown == lines  # every model warning is in analyze's result, in the same order


def test_solve_and_sweep_print_the_same_lines():
    problem = _odd_problem()
    assert layout_warnings(problem, "p.toml", "solve") == [
        f"warning: {w}" for w in model_warnings(problem)
    ]


def test_a_plausible_supported_model_has_no_model_warnings():
    assert model_warnings(load_problem_dict(machine_dict())) == []
