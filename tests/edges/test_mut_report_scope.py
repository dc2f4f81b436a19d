"""An equivalent entry scoped to one function matches that function's mutants only.

A line as common as ``False,`` can be an equivalent mutation in one function and a real one
in another of the same module: ``equivalent.toml`` entries may carry ``function`` for that
(``tests/mutation/mutate.py``, ``equivalents`` and ``is_equivalent``).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mutation"))

import mutate

MOD = "mountopt/batch/engine.py"


def test_a_mutant_names_its_bare_function():
    method = "mountopt.batch.engine.xǁBatchEvaluatorǁwith_frequencies__mutmut_23"
    assert mutate.function_of(method) == "with_frequencies"
    function = "mountopt.dynamics.static.x__solve_on_restrained__mutmut_9"
    assert mutate.function_of(function) == "_solve_on_restrained"
    assert mutate.function_of("mountopt.x_f__mutmut_12") == "f"


def test_a_scoped_entry_matches_its_function_and_no_other(tmp_path, monkeypatch):
    toml = tmp_path / "equivalent.toml"
    toml.write_text(
        '[[equivalent]]\nmodule = "mountopt/batch/engine.py"\nremoved = "False,"\n'
        'added = "True,"\nfunction = "with_frequencies"\nreason = "r"\n'
        '[[equivalent]]\nmodule = "mountopt/batch/engine.py"\nremoved = "a"\nadded = "b"\n'
        'reason = "unscoped"\n'
    )
    monkeypatch.setattr(mutate, "EQUIVALENT", toml)
    known = mutate.equivalents()
    inside = "mountopt.batch.engine.xǁBatchEvaluatorǁwith_frequencies__mutmut_23"
    outside = "mountopt.batch.engine.xǁBatchEvaluatorǁscreen__mutmut_7"
    assert mutate.is_equivalent(known, MOD, inside, "False,", "True,")
    assert not mutate.is_equivalent(known, MOD, outside, "False,", "True,")
    assert not mutate.is_equivalent(known, "mountopt/batch/modes.py", inside, "False,", "True,")
    # an entry without `function` matches in every function of its module
    assert mutate.is_equivalent(known, MOD, outside, "a", "b")
    assert not mutate.is_equivalent(known, MOD, outside, "a", "c")
