"""The mutation report's counting (``tests/mutation/mutate.py``): which mutants a sampled
module's score counts, killed first or since, equivalent, open and pending."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "mutation"))
import mutate
from scores import wilson

MOD = "mountopt/dynamics/fake.py"


def _setup(tmp_path, monkeypatch, codes, drawn, first):
    (tmp_path / "mountopt/dynamics").mkdir(parents=True)
    (tmp_path / (MOD + ".meta")).write_text(json.dumps({"exit_code_by_key": codes}))
    (tmp_path / mutate.SAMPLE).write_text(json.dumps(dict.fromkeys(drawn, 1)))
    (tmp_path / mutate.FIRST).write_text(json.dumps(first))
    monkeypatch.setattr(mutate, "MUTANTS", tmp_path)
    # the survivors' diffs: "eq" ones match an equivalent.toml entry
    monkeypatch.setattr(mutate, "diff_of", lambda name: ("old", "eq" if "eq" in name else name))
    known = {(MOD, "old", "eq"): "reason"}
    return known


def test_a_sampled_module_counts_its_drawn_mutants_only(tmp_path, monkeypatch):
    codes = {
        "k1": 1, "k2": 1, "t1": -24, "since": 1, "eq1": 0, "open1": 0, "none1": 33,
        "pend": None, "undrawn_killed": 1, "undrawn_open": 0, "never": None,
    }  # fmt: skip
    drawn = ["k1", "k2", "t1", "since", "eq1", "open1", "none1", "pend"]
    first = {"since": 0}  # survived at its first run, killed since
    known = _setup(tmp_path, monkeypatch, codes, drawn, first)
    first = mutate.record_first_verdicts([MOD])
    assert first["since"] == 0 and first["k1"] == 1 and "pend" not in first
    out: list[str] = []
    t = mutate.tally(MOD, first, set(drawn), known, out)
    assert (t.mutants, t.counted) == (11, 8)
    assert (t.killed_first, t.killed_since, t.timeout) == (3, 1, 1)
    assert (t.equivalent, t.open, t.pending) == (1, 2, 1)
    assert len(out) == 2 and any("no selected test calls it" in line for line in out)
    score, interval = mutate.score_cells(t)
    assert score == "4/7 = 57.1 %"  # pending counts as not killed
    lo, hi = wilson(4, 7)
    assert interval == f"[{100 * lo:.1f}, {100 * hi:.1f}] %"


def test_a_module_run_in_full_counts_every_mutant_exactly(tmp_path, monkeypatch):
    codes = {"a": 1, "b": 1, "c": 0, "eq": 0}
    known = _setup(tmp_path, monkeypatch, codes, ["a"], {})
    t = mutate.tally(MOD, mutate.record_first_verdicts([MOD]), {"a"}, known, [])
    assert (t.counted, t.killed_first, t.equivalent, t.open) == (4, 2, 1, 1)
    assert mutate.score_cells(t) == ("2/3 = 66.7 %", "exact (full run)")


def test_a_new_draw_takes_only_names_not_drawn_and_records_them(tmp_path, monkeypatch):
    codes = {f"m{i}": (1 if i < 5 else None) for i in range(20)}
    _setup(tmp_path, monkeypatch, codes, ["m0", "m7"], {})
    run = mutate.sample([MOD], 6, seed=3)
    drawn = json.loads((tmp_path / mutate.SAMPLE).read_text())
    new = set(drawn) - {"m0", "m7"}
    assert len(new) == 6 and len(drawn) == 8
    assert set(run) == {n for n in new if codes[n] is None}  # a drawn verdict is reused
    assert (
        mutate.sample([MOD], 100, seed=4)
        and len(json.loads((tmp_path / mutate.SAMPLE).read_text())) == 20
    )


def test_a_draw_up_to_a_total_counts_the_drawn_names_that_still_exist(tmp_path, monkeypatch):
    # --sample-to N: draw only what brings the file's sample to N. A drawn name whose
    # mutant no longer exists (its function changed and was renumbered) does not count.
    codes = {f"m{i}": None for i in range(20)}
    _setup(tmp_path, monkeypatch, codes, ["m0", "m7", "gone"], {})
    run = mutate.sample([MOD], 6, seed=3, total=True)
    drawn = json.loads((tmp_path / mutate.SAMPLE).read_text())
    assert len(set(drawn) & set(codes)) == 6 and len(run) == 4
    assert not (set(run) & {"m0", "m7"})
    assert mutate.sample([MOD], 6, seed=5, total=True) == []  # already 6: nothing more
    assert len(mutate.sample([MOD], 5, seed=5, total=True)) == 0  # never draws back
    assert len(mutate.sample([MOD], 9, seed=5, total=True)) == 3


@pytest.mark.parametrize("code", sorted(mutate.KILLED))
def test_every_kill_code_is_killed_and_the_timeouts_are_among_them(code):
    assert code not in mutate.NO_TESTS and code != mutate.SURVIVED
    assert mutate.TIMEOUT <= mutate.KILLED


def test_a_covered_file_left_as_a_plain_copy_is_removed_and_its_tests_retraced(
    tmp_path, monkeypatch
):
    # mutmut keeps a plain copy newer than its source: a file added to only_mutate after a
    # run would never be mutated. The copy without a .meta goes, a mutated one stays, and
    # the tests under the retrace paths are forgotten in the stats (traced again as new).
    monkeypatch.setattr(mutate, "MUTANTS", tmp_path)
    monkeypatch.setattr(mutate, "MODULES", ("mountopt/a.py", "mountopt/b.py"))
    (tmp_path / "mountopt").mkdir()
    for name in ("a.py", "b.py", "b.py.meta"):
        (tmp_path / "mountopt" / name).write_text("{}")
    durations = {"tests/optimize/t.py::x": 1.0, "tests/batch/t.py::y": 2.0}
    stats = {"duration_by_test": durations, "other": [1]}
    (tmp_path / "mutmut-stats.json").write_text(json.dumps(stats))
    assert mutate.stale_copies(("tests/optimize",)) == ["mountopt/a.py"]
    assert not (tmp_path / "mountopt/a.py").exists() and (tmp_path / "mountopt/b.py").exists()
    kept = json.loads((tmp_path / "mutmut-stats.json").read_text())
    assert kept == {"duration_by_test": {"tests/batch/t.py::y": 2.0}, "other": [1]}
    assert mutate.stale_copies() == []  # nothing left to do: the stats stay as they are
    assert json.loads((tmp_path / "mutmut-stats.json").read_text()) == kept


def test_a_copy_whose_source_was_deleted_is_removed_and_the_others_stay(tmp_path, monkeypatch):
    # mutmut never deletes in mutants/: a test file folded into another would still be
    # collected there and fail the stats pass. Only copies without a source go, with their
    # .meta and .spans; files outside mountopt/ and tests/ are left alone.
    tree, mutants = tmp_path / "tree", tmp_path / "mutants"
    monkeypatch.setattr(mutate, "MUTANTS", mutants)
    for base in (tree, mutants):
        for name in ("mountopt/kept.py", "tests/batch/test_kept.py", "benchmarks/x.py"):
            (base / name).parent.mkdir(parents=True, exist_ok=True)
            (base / name).write_text("")
    for name in (
        "mountopt/gone.py",
        "mountopt/gone.py.meta",
        "mountopt/gone.py.spans",
        "tests/batch/test_gone.py",
        "benchmarks/gone.py",
    ):
        (mutants / name).write_text("")
    assert mutate.orphan_copies(tree) == ["mountopt/gone.py", "tests/batch/test_gone.py"]
    left = sorted(p.relative_to(mutants).as_posix() for p in mutants.rglob("*") if p.is_file())
    assert left == [
        "benchmarks/gone.py",
        "benchmarks/x.py",
        "mountopt/kept.py",
        "tests/batch/test_kept.py",
    ]
    assert mutate.orphan_copies(tree) == []


def test_functions_the_traces_predate_are_the_new_and_changed_ones():
    # a function split out since the last full trace is linked to no unchanged test, so its
    # mutants would be "no tests" survivors, and a changed one may reach other functions:
    # both force a trace; a removed function does not, and an unrecorded trace counts all.
    stats = {"function_hashes": {"m.x_a": "1", "m.x_b": "2", "m.x__split": "3"}}
    same = {"m.x_a": "1", "m.x_b": "2", "m.x__split": "3"}
    assert mutate.untraced_functions(stats, {"m.x_a": "1", "m.x_b": "2", "m.x_gone": "9"}) == {
        "m.x__split"
    }
    assert mutate.untraced_functions(stats, {**same, "m.x_b": "7"}) == {"m.x_b"}
    assert mutate.untraced_functions(stats, same) == set()
    assert mutate.untraced_functions(stats, None) == {"m.x_a", "m.x_b", "m.x__split"}
