"""The fuzz targets: each a strategy and what is checked of every example it draws.

The properties (what outcome is allowed) are in :mod:`tests.fuzz.properties`.
"""

from __future__ import annotations

import json
import os
import shutil
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hypothesis import strategies as st

from mountopt.model import InputError, load_catalogs, load_problem

from . import strategies as fs
from .degenerate import degenerate_models, resume_faults, run_degenerate_model, run_resume_fault
from .generated import generated_problems
from .properties import (
    ANALYSIS_SEEDS,
    CATALOG_SEEDS,
    PATHS_CATALOG,
    PATHS_PROBLEM,
    PROBLEM_SEEDS,
    Seed,
    Workspace,
    _assert_finite,
    _files_of_problem,
    _record,
    _write,
    check_cli,
    check_input_error,
    check_valid_problem,
    load_and_check,
)
from .toml_writer import dumps

__all__ = ["TARGETS", "Target"]


@dataclass(frozen=True)
class Target:
    """A fuzz target: a strategy and what to do with each example.

    Attributes
    ----------
    name : str
        The target's name in reports.
    strategy : hypothesis.strategies.SearchStrategy
        Its examples.
    run : callable
        ``run(workspace, example) -> outcome``.
    share : float
        Its share of the examples of a benchmark run (relative).
    """

    name: str
    strategy: st.SearchStrategy[Any]
    run: Callable[[Workspace, Any], str]
    share: float = 1.0


def _problem_random_document(ws: Workspace, doc: Any) -> str:
    path = ws.folder("problems") / "fuzz-random.toml"
    _write(path, dumps(doc))
    return _record("problem_random_document", load_and_check(path, doc)[0])


def _catalog_files_check(paths: list[Path]) -> str:
    files = {str(p): "toml" for p in paths}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            catalog = load_catalogs(paths)
        except InputError as err:
            assert not caught, [str(w.message) for w in caught]
            return check_input_error(err, files)
    assert not caught, [str(w.message) for w in caught]
    from mountopt.cli.catalog import type_to_dict

    for t in catalog:
        _assert_finite(t, f"type {t.name!r}")
        json.dumps(type_to_dict(t), allow_nan=False)
    return "loaded"


def _catalog_random_document(ws: Workspace, doc: Any) -> str:
    path = ws.folder("catalogs") / "fuzz-random.toml"
    _write(path, dumps(doc))
    return _record("catalog_random_document", _catalog_files_check([path]))


def _problem_mutation(ws: Workspace, example: Any) -> str:
    seed, (doc, _log) = example
    path = ws.folder(PROBLEM_SEEDS[seed].folder) / "fuzz-mutation.toml"
    _write(path, dumps(doc))
    return _record("problem_mutation", load_and_check(path, doc)[0])


def _problem_units(ws: Workspace, example: Any) -> str:
    seed, (doc, _log) = example
    path = ws.folder(PROBLEM_SEEDS[seed].folder) / "fuzz-units.toml"
    _write(path, dumps(doc))
    return _record("problem_unit_strings", load_and_check(path, doc, analyze=True)[0])


def _catalog_mutation(ws: Workspace, example: Any) -> str:
    seed, (doc, _log) = example
    path = ws.folder(CATALOG_SEEDS[seed].folder) / "fuzz-mutation-catalog.toml"
    _write(path, dumps(doc))
    outcome = _catalog_files_check([path])
    names = (
        [t.get("name") for t in doc.get("types", []) if isinstance(t, dict)]
        if isinstance(doc.get("types"), list)
        else []
    )
    names = [n for n in names if isinstance(n, str)]
    if outcome == "loaded" and names:  # the catalogue through a problem that uses its types
        problem = dict(PATHS_PROBLEM, catalogs=[path.name])
        problem["mounts"] = [
            dict(m, type=names[i % len(names)]) for i, m in enumerate(problem["mounts"])
        ]
        problem_path = path.parent / "fuzz-mutation-catalog-problem.toml"
        _write(problem_path, dumps(problem))
        outcome = "loaded; problem " + load_and_check(problem_path, problem)[0]
    return _record("catalog_mutation", outcome)


def _problem_bytes(ws: Workspace, example: Any) -> str:
    seed, (raw, _how) = example
    path = ws.folder(PROBLEM_SEEDS[seed].folder) / "fuzz-bytes.toml"
    _write(path, raw)
    return _record("problem_bytes", load_and_check(path, None)[0])


def _problem_generated(ws: Workspace, doc: Any) -> str:
    path = ws.folder("problems") / "fuzz-generated.toml"
    _write(path, dumps(doc))
    return _record("problem_generated", load_and_check(path, doc, analyze=True)[0])


def _analyze_mutation(ws: Workspace, example: Any) -> str:
    seed, (doc, _log) = example
    path = ws.folder(ANALYSIS_SEEDS[seed].folder) / "fuzz-analyze.toml"
    _write(path, dumps(doc))
    return _record("analyze_mutation", load_and_check(path, doc, analyze=True)[0])


def _paths_case(ws: Workspace) -> Path:
    """A fresh folder ``case/prob`` with files, folders and links of every kind."""
    case = ws.folder("paths") / "case"
    if case.exists():
        shutil.rmtree(case)
    prob = case / "prob"
    prob.mkdir(parents=True)
    (prob / "cat.toml").write_text(PATHS_CATALOG, encoding="utf-8")
    (case / "outside-cat.toml").write_text(PATHS_CATALOG, encoding="utf-8")
    (prob / "empty.toml").write_bytes(b"")
    (prob / "bin.toml").write_bytes(b'family = "\xff\xfe"\n')
    (prob / "dir").mkdir()
    (prob / "dir.toml").mkdir()
    (prob / "spectrum.csv").write_text("# f, v\n1.0, 0.001\n10.0, 0.002\n", encoding="utf-8")
    for name, target in (
        ("link-cat", "cat.toml"),
        ("link-dir", "dir"),
        ("dangling", "missing.toml"),
        ("loop-a", "loop-b"),
        ("loop-b", "loop-a"),
        ("self-loop", "self-loop"),
        ("link-self", "p.toml"),
    ):
        os.symlink(target, prob / name)
    os.mkfifo(prob / "fifo")
    return prob


def _entry(prob: Path, entry: str) -> str:
    return entry.replace("{abs}", str(prob))


def _hostile_paths(ws: Workspace, example: Any) -> str:
    where, entries, via_cli = example
    prob = _paths_case(ws)
    entries = [_entry(prob, e) for e in entries]
    doc = json.loads(json.dumps(PATHS_PROBLEM))
    if where == "problem_path":
        path = prob / entries[0]
        (prob / "p.toml").write_text(dumps(dict(doc, catalogs=["cat.toml"])), encoding="utf-8")
        files = {str(path): "toml", os.path.normpath(path.parent / "cat.toml"): "toml"}
    else:
        if where == "catalogs":
            doc["catalogs"] = entries
        else:
            doc["catalogs"] = ["cat.toml"]
            doc["floor_excitations"] = [
                {
                    "name": "floor",
                    "direction": [0.0, 1.0, 0.0],
                    "spectrum_file": entries[0],
                    "quantity": "velocity",
                }
            ]
        path = prob / "p.toml"
        _write(path, dumps(doc))
        files = _files_of_problem(path, doc)
    if via_cli and "\x00" not in str(path):  # a real command line cannot hold a NUL
        outcome = check_cli(["analyze", str(path), "--json"], files, json_mode=True)
    else:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                problem = load_problem(path)
                outcome = "loaded"
            except InputError as err:
                outcome = check_input_error(err, files)
                problem = None
        assert not caught, [str(w.message) for w in caught]
        if problem is not None:
            check_valid_problem(problem)
    return _record("hostile_paths", f"{where}: {outcome}")


def _cli_analyze(ws: Workspace, example: Any) -> str:
    seed, (doc, _log), json_mode = example
    path = ws.folder(ANALYSIS_SEEDS[seed].folder) / "fuzz-cli.toml"
    _write(path, dumps(doc))
    args = ["analyze", str(path)] + (["--json"] if json_mode else [])
    files = _files_of_problem(path, doc)
    return _record("cli_analyze", check_cli(args, files, json_mode=json_mode))


def _cli_catalog(ws: Workspace, example: Any) -> str:
    seed, (doc, _log), command, json_mode, name = example
    path = ws.folder(CATALOG_SEEDS[seed].folder) / "fuzz-cli-catalog.toml"
    _write(path, dumps(doc))
    if command == "list":
        args = ["catalog", "list", str(path)]
    else:
        if name is None:
            types = doc.get("types") if isinstance(doc, dict) else None
            first = types[0] if isinstance(types, list) and types else None
            name = first.get("name") if isinstance(first, dict) else None
            name = name if isinstance(name, str) and "\x00" not in name else "ES 1x50"
        args = ["catalog", "show", name, "--catalog", str(path)]
    args += ["--json"] if json_mode else []
    return _record("cli_catalog", check_cli(args, {str(path): "toml"}, json_mode=json_mode))


def _seeded(seeds: dict[str, Seed], make: Callable[[dict[str, Any]], st.SearchStrategy[Any]]):
    return st.sampled_from(sorted(seeds)).flatmap(
        lambda name: st.tuples(st.just(name), make(seeds[name].data))
    )


def _bytes_of(name: str) -> st.SearchStrategy[Any]:
    text = PROBLEM_SEEDS[name].source.read_text(encoding="utf-8")
    return st.tuples(st.just(name), fs.damaged_bytes(text))


_cli_names = st.one_of(
    st.none(),
    st.sampled_from(("ES 1x50", "R1", "es 1x50", "", " ")),
    fs.texts().map(lambda s: s.replace("\x00", "?")),  # no NUL in a real command line
)

TARGETS: tuple[Target, ...] = (
    Target("problem_random_document", fs.documents(), _problem_random_document, 1.0),
    Target("catalog_random_document", fs.documents(), _catalog_random_document, 0.6),
    Target("problem_mutation", _seeded(PROBLEM_SEEDS, fs.mutations), _problem_mutation, 2.5),
    Target(
        "problem_unit_strings", _seeded(PROBLEM_SEEDS, fs.numeric_mutations), _problem_units, 1.2
    ),
    Target("catalog_mutation", _seeded(CATALOG_SEEDS, fs.mutations), _catalog_mutation, 1.5),
    Target(
        "problem_bytes",
        st.sampled_from(sorted(PROBLEM_SEEDS)).flatmap(_bytes_of),
        _problem_bytes,
        0.8,
    ),
    Target("problem_generated", generated_problems(), _problem_generated, 1.5),
    Target(
        "analyze_mutation", _seeded(ANALYSIS_SEEDS, fs.numeric_mutations), _analyze_mutation, 0.6
    ),
    Target(
        "hostile_paths",
        st.tuples(
            st.sampled_from(("catalogs", "spectrum_file", "problem_path")),
            st.lists(fs.path_entries(), min_size=1, max_size=3),
            st.booleans(),
        ),
        _hostile_paths,
        0.6,
    ),
    Target(
        "cli_analyze",
        st.sampled_from(sorted(ANALYSIS_SEEDS)).flatmap(
            lambda n: st.tuples(
                st.just(n),
                st.one_of(
                    fs.numeric_mutations(ANALYSIS_SEEDS[n].data),
                    fs.mutations(ANALYSIS_SEEDS[n].data, 2),
                ),
                st.booleans(),
            )
        ),
        _cli_analyze,
        0.5,
    ),
    Target(
        "cli_catalog",
        st.sampled_from(sorted(CATALOG_SEEDS)).flatmap(
            lambda n: st.tuples(
                st.just(n),
                fs.mutations(CATALOG_SEEDS[n].data, 2),
                st.sampled_from(("list", "show")),
                st.booleans(),
                _cli_names,
            )
        ),
        _cli_catalog,
        0.4,
    ),
    Target("degenerate_model", degenerate_models(), run_degenerate_model, 1.0),
    Target("resume_fault", resume_faults(), run_resume_fault, 0.15),
)
"""Every fuzz target, in report order."""
