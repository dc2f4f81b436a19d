"""Mutation testing of the kernel and the optimiser with mutmut (`make mutate`; not in CI).

    python tests/mutation/mutate.py [FILE ...] [--fresh] [--report-only]
                                    [--sample N | --sample-to N] [--seed S]
                                    [--mutant NAME ...] [--children K]

FILE: source files to mutate (default: every module of ``MODULES`` below). The run is
incremental: mutmut keeps its verdicts in ``mutants/`` and re-tests only the mutants of
functions that changed; this driver also re-tests the survivors of the files asked for (a new
test may kill them) unless ``--report-only``. ``--fresh`` forgets every verdict of those files.

``--sample N`` draws, per file, N more of its mutants at random (``random.Random(seed)``, over
the sorted names not yet drawn, whatever their verdict) and runs those without a verdict,
with the sample's survivors again. The drawn names are kept in ``mutants/sample.json``; the
union of the draws of several seeds is a simple random sample of each file. ``--sample-to
N`` draws only what brings each file's sample up to N. ``--children K`` runs K mutants at
once (default 1; the machine's cores are shared). ``--mutant``
runs the named mutants (e.g. survivors a new test should kill); they count in a module's
score only if the module was run in full or they were drawn.

Each mutant runs only the tests that call the mutated function (mutmut's stats run finds
them), in a forked child, niced, one at a time unless ``--children`` (the machine's 2 cores
are shared), fastest tests first (``mutation_order.py``; mutmut stops at the first failure).

The report gives, per module: mutants; counted (all when every mutant has a verdict, else
the random sample); of those, killed at their first run ("killed by the suite"), survivors
killed since (first verdicts are kept in ``mutants/first-verdicts.json``), survivors listed
in ``equivalent.toml`` (with the reason each cannot change behaviour), open survivors, and
pending (drawn, not yet run: counted as not killed). The score is killed / (counted −
equivalent); for a sample, with its 95 % Wilson interval on the module's score, and a
pooled stratified estimate over the modules (``scores.py``). A sample's score is never the
module's. A survivor that is neither killed nor listed is printed with its diff: kill it
with a test, or list it with a reason.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from scores import Stratum, pooled, wilson

ROOT = Path(__file__).resolve().parents[2]
MUTANTS = ROOT / "mutants"
MUTMUT = [sys.executable, "-m", "mutmut"]
EQUIVALENT = Path(__file__).with_name("equivalent.toml")
SAMPLE = "sample.json"  # in mutants/: the randomly drawn mutants, with the seed of their draw
FIRST = "first-verdicts.json"  # in mutants/: each mutant's first verdict

#: The modules the issue asks to cover, in the order of priority.
MODULES = (
    "mountopt/dynamics/isolation.py",
    "mountopt/dynamics/static.py",
    "mountopt/dynamics/assembly.py",
    "mountopt/optimize/symmetry.py",
    "mountopt/sweep/pareto.py",
    "mountopt/dynamics/elements.py",
    "mountopt/dynamics/mass.py",
    "mountopt/dynamics/modes.py",
    "mountopt/dynamics/response.py",
    "mountopt/dynamics/base_excitation.py",
    "mountopt/dynamics/condensation.py",
    "mountopt/dynamics/decoupling.py",
    "mountopt/dynamics/frequency_dependent.py",
    "mountopt/dynamics/nonlinear.py",
    "mountopt/dynamics/support.py",
    "mountopt/dynamics/excitation.py",
    "mountopt/dynamics/inclination.py",
    "mountopt/batch/candidates.py",
    "mountopt/batch/curvetable.py",
    "mountopt/batch/verify.py",
    "mountopt/batch/condensed.py",
    "mountopt/batch/engine.py",
    "mountopt/batch/layout.py",
    "mountopt/batch/modes.py",
    "mountopt/batch/responses.py",
    "mountopt/batch/statics.py",
    "mountopt/batch/tolerance.py",
    "mountopt/optimize/discrete.py",
    "mountopt/optimize/evaluate.py",
    "mountopt/optimize/closest.py",
    "mountopt/optimize/leafbound.py",
    "mountopt/optimize/nodebound.py",
    "mountopt/optimize/centrebound.py",
    "mountopt/optimize/space.py",
    "mountopt/optimize/solve.py",
    "mountopt/optimize/regions.py",
    "mountopt/optimize/robust.py",
    "mountopt/optimize/diagnose.py",
    "mountopt/optimize/angles.py",
    "mountopt/optimize/roll.py",
    "mountopt/optimize/positions.py",
    "mountopt/optimize/joint.py",
    "mountopt/optimize/convex.py",
    "mountopt/optimize/parallel.py",
    "mountopt/optimize/incumbent.py",
    "mountopt/optimize/objective.py",
    "mountopt/batch/enclosure.py",
    "mountopt/dynamics/tilt.py",
)

#: mutmut's exit codes of a mutant whose tests failed, or ran out of their CPU-time limit (a
#: multiple of the clean run's, so the load does not cause it: mutmut counts it as killed).
KILLED = {1, 3, 24, -24, 36, 152, 255}
#: Of those, the CPU-time limit: (clean time of its tests + 1 s) x 15 x 2 (mutmut's
#: timeout_multiplier and timeout_constant), a hang or a slowdown of more than 30x.
TIMEOUT = {24, -24, 36, 152, 255}
NO_TESTS = {5, 33}  # no selected test calls the mutated function: counted as surviving
SURVIVED = 0
NOT_RUN = {None, 2}


def module_name(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".")


def load_meta(path: str) -> dict:
    meta = MUTANTS / (path + ".meta")
    return json.loads(meta.read_text()) if meta.exists() else {"exit_code_by_key": {}}


def load_json(name: str) -> dict:
    path = MUTANTS / name
    return json.loads(path.read_text()) if path.exists() else {}


def save_json(name: str, data: dict) -> None:
    (MUTANTS / name).write_text(json.dumps(data, indent=1, sort_keys=True))


def record_first_verdicts(paths: list[str]) -> dict[str, int]:
    """Keep the first verdict ever given to each mutant (``mutants/first-verdicts.json``), so
    the report can tell the mutants the suite killed from the survivors new tests killed."""
    first = load_json(FIRST)
    for path in paths:
        for key, code in load_meta(path)["exit_code_by_key"].items():
            if code not in NOT_RUN:
                first.setdefault(key, code)
    if MUTANTS.exists():
        save_json(FIRST, first)
    return first


def reset(path: str, fresh: bool, only: set[str] | None = None) -> list[str]:
    """Forget the survivors (or, fresh, every verdict) of one file, so they run again; their
    names. ``only``: forget only the survivors among these names."""
    meta_path = MUTANTS / (path + ".meta")
    if not meta_path.exists():
        return []
    meta = json.loads(meta_path.read_text())
    codes = meta["exit_code_by_key"]
    names = []
    for key, code in codes.items():
        if only is not None and key not in only:
            continue
        if code is not None and (fresh or code not in KILLED):
            codes[key] = None
            names.append(key)
    meta_path.write_text(json.dumps(meta, indent=4))
    return names


def diff_of(name: str) -> tuple[str, str]:
    """The removed and added source lines of a mutant (stripped), from ``mutmut show``."""
    out = subprocess.run([*MUTMUT, "show", name], capture_output=True, text=True, cwd=ROOT)
    removed = [ln[1:].strip() for ln in out.stdout.splitlines() if ln.startswith("- ")]
    added = [ln[1:].strip() for ln in out.stdout.splitlines() if ln.startswith("+ ")]
    return " / ".join(removed), " / ".join(added)


def equivalents() -> dict[tuple[str, ...], str]:
    """``equivalent.toml`` as (module, removed, added) → reason; an entry with a ``function``
    key (a line common enough to occur elsewhere in the module) is keyed (module, removed,
    added, function) and matches the mutants of that function only."""
    data = tomllib.loads(EQUIVALENT.read_text()) if EQUIVALENT.exists() else {}
    table = {}
    for entry in data.get("equivalent", []):
        added = entry["added"] if isinstance(entry["added"], list) else [entry["added"]]
        scope = (entry["function"],) if "function" in entry else ()
        for one in added:
            table[(entry["module"], entry["removed"], one, *scope)] = entry["reason"]
    return table


def function_of(name: str) -> str:
    """The bare function name of a mutant: ``…xǁClassǁmethod__mutmut_3`` → ``method``,
    ``…x_function__mutmut_3`` → ``function``."""
    mangled = name.rsplit("__mutmut_", 1)[0].rsplit(".", 1)[-1]
    return mangled.rsplit("ǁ", 1)[-1] if "ǁ" in mangled else mangled.removeprefix("x_")


def is_equivalent(known: dict, path: str, name: str, removed: str, added: str) -> bool:
    """Whether the survivor ``name`` (its diff ``removed`` → ``added``) is listed."""
    return (path, removed, added) in known or (path, removed, added, function_of(name)) in known


@dataclass
class Tally:
    """The verdicts of one module's counted mutants (all of them when run in full, else the
    random sample's)."""

    mutants: int
    counted: int = 0
    killed_first: int = 0
    killed_since: int = 0
    equivalent: int = 0
    open: int = 0
    pending: int = 0  # in the sample, not yet run: counted as not killed
    timeout: int = 0  # of the killed, by the CPU-time limit


def tally(path: str, first: dict[str, int], drawn: set[str], known, open_out: list) -> Tally:
    """Count one module; append its unexplained survivors (with their diff) to ``open_out``."""
    codes = load_meta(path)["exit_code_by_key"]
    full = all(c not in NOT_RUN for c in codes.values())
    t = Tally(mutants=len(codes))
    for name, code in sorted(codes.items()):
        if not full and name not in drawn:
            continue
        t.counted += 1
        if code in NOT_RUN:
            t.pending += 1
        elif code in KILLED:
            t.timeout += code in TIMEOUT
            if first.get(name, code) in KILLED:
                t.killed_first += 1
            else:
                t.killed_since += 1
        else:
            removed, added = diff_of(name)
            if is_equivalent(known, path, name, removed, added):
                t.equivalent += 1
            else:
                t.open += 1
                why = " (no selected test calls it)" if code in NO_TESTS else ""
                open_out.append(f"{name}{why}\n    - {removed}\n    + {added}")
    return t


def score_cells(t: Tally) -> tuple[str, str]:
    """The score and its 95 % Wilson interval (none when every mutant was run)."""
    judged = t.counted - t.equivalent
    if not judged:
        return "–", "–"
    killed = t.killed_first + t.killed_since
    score = f"{killed}/{judged} = {100.0 * killed / judged:.1f} %"
    if t.counted == t.mutants and not t.pending:
        return score, "exact (full run)"
    lo, hi = wilson(killed, judged)
    return score, f"[{100 * lo:.1f}, {100 * hi:.1f}] %"


def report(paths: list[str]) -> tuple[str, list[str]]:
    """Markdown table of the scores and the list of unexplained survivors."""
    known, first, drawn = equivalents(), record_first_verdicts(paths), set(load_json(SAMPLE))
    rows = ["| module | mutants | counted | killed by the suite | survivors killed since | "
            "equivalent | open survivors | pending | score of non-equivalent | "
            "95 % interval (Wilson) |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"]  # fmt: skip
    open_survivors: list[str] = []
    strata = []
    for path in paths:
        t = tally(path, first, drawn, known, open_survivors)
        if not t.counted:
            continue
        score, interval = score_cells(t)
        run = "full" if t.counted == t.mutants else "sample"
        rows.append(
            f"| `{path}` | {t.mutants} | {t.counted} ({run}) | {t.killed_first}"
            f"{f' ({t.timeout} by the time limit)' if t.timeout else ''} | "
            f"{t.killed_since} | {t.equivalent} | {t.open} | {t.pending} | {score} | {interval} |"
        )
        strata.append(Stratum(t.mutants, t.counted, t.equivalent, t.killed_first + t.killed_since))
    if any(s.judged for s in strata):
        p, lo, hi = pooled(strata)
        n = sum(s.sampled for s in strata)
        rows.append(
            f"\nPooled over the {len(strata)} modules above ({n} mutants counted of "
            f"{sum(s.mutants for s in strata)}; stratified, weighted by each module's estimated "
            f"non-equivalent mutants): **{100 * p:.1f} %**, 95 % interval "
            f"[{100 * lo:.1f}, {100 * hi:.1f}] % (Wilson at the effective sample size)."
        )
    return "\n".join(rows), open_survivors


def stale_copies(retrace: tuple[str, ...] = ("",)) -> list[str]:
    """Remove the plain copies in ``mutants/`` of covered files that mutmut never mutated.

    mutmut copies a file outside ``only_mutate`` as is, and later keeps any copy newer than
    its source ("unmodified"): a file added to ``only_mutate`` after a run is then never
    mutated, and the stats pass never traced its functions. Its copy (a file without a
    ``.meta``) is removed so the next run mutates it, and the tests whose node id starts with
    one of ``retrace`` (default: every test) are forgotten in the stats so mutmut traces them
    again as new tests (their verdicts are kept; mutmut re-runs the survivors of functions
    they newly reach). Returns the files removed.
    """
    removed = []
    for path in MODULES:
        copy = MUTANTS / path
        if copy.exists() and not (MUTANTS / (path + ".meta")).exists():
            copy.unlink()
            removed.append(path)
    stats_path = MUTANTS / "mutmut-stats.json"
    if removed and stats_path.exists():
        stats = json.loads(stats_path.read_text())
        durations = stats["duration_by_test"]
        for test in [t for t in durations if t.startswith(retrace)]:
            del durations[test]
        stats_path.write_text(json.dumps(stats, indent=4))
    return removed


def orphan_copies(root: Path | None = None) -> list[str]:
    """Remove the copies in ``mutants/`` of files deleted from the tree since they were copied.

    mutmut copies the source and test folders into ``mutants/`` but never deletes there: a
    test file removed (or folded into another) since the last run would still be collected,
    and fail against today's code, so the stats pass stops. Every ``.py`` under
    ``mutants/mountopt`` and ``mutants/tests`` whose source is gone is removed, with its
    ``.meta`` and ``.spans``. Returns the files removed (relative paths).
    """
    root = ROOT if root is None else root
    removed = []
    for folder in ("mountopt", "tests"):
        for copy in sorted((MUTANTS / folder).rglob("*.py")):
            relative = copy.relative_to(MUTANTS)
            if not (root / relative).exists():
                for extra in (copy, Path(f"{copy}.meta"), Path(f"{copy}.spans")):
                    extra.unlink(missing_ok=True)
                removed.append(relative.as_posix())
    return removed


TRACED = "traced-functions.json"  # in mutants/


def untraced_functions(stats: dict, traced: dict[str, str] | None) -> set[str]:
    """Functions of the mutated code that the tests' traces predate: new, or changed since.

    mutmut re-traces only new or changed test files. A function added to a covered module
    since (a function split out of ``dominates`` in the sixth round) is then linked to no
    unchanged test that calls it, and each of its mutants is a "no tests" survivor; a
    changed function may call others than before, and their mutants would not run the
    unchanged tests that now reach them. ``traced`` maps each function to its source hash
    at the last full trace (None: never recorded, so every function counts).
    """
    traced = traced or {}
    return {f for f, h in stats["function_hashes"].items() if traced.get(f) != h}


def generate(env: dict, retrace: tuple[str, ...] = ("",)) -> None:
    """Create the mutants and the stats (which test calls which function), traced afresh
    for every test when the mutated code holds functions the traces predate.

    mutmut does both at the start of every run; a run asked for a mutant name that matches
    nothing stops right after them (it then exits with an assertion: expected here). Copies
    whose source is gone (:func:`orphan_copies`) and covered files mutmut left unmutated
    (:func:`stale_copies`) are handled first; then, if :func:`untraced_functions` finds any,
    the stats of the tests under ``retrace`` (default: every test) are forgotten and traced
    again (their verdicts are kept; mutmut
    re-runs the survivors of functions they newly reach). The function set of that full
    trace is recorded in ``traced-functions.json``.
    """
    orphans = orphan_copies()
    if orphans:
        print(f"removed {len(orphans)} copies whose source is gone: {', '.join(orphans)}")
    gone = stale_copies(retrace)
    if gone:
        print(f"mutating {len(gone)} files left as plain copies: {', '.join(gone)}")
    command = ["nice", "-n", "10", *MUTMUT, "run", "--max-children", "1", "no_such_mutant_*"]
    subprocess.run(command, cwd=ROOT, env=env, check=False, capture_output=True)
    stats_path = MUTANTS / "mutmut-stats.json"
    stats = json.loads(stats_path.read_text())
    traced = load_json(TRACED) if (MUTANTS / TRACED).exists() else None
    new = untraced_functions(stats, traced)
    if new:
        print(f"{len(new)} functions new or changed since the tests' traces: tracing again")
        durations = stats["duration_by_test"]
        for test in [t for t in durations if t.startswith(retrace)]:
            del durations[test]
        stats_path.write_text(json.dumps(stats, indent=4))
        subprocess.run(command, cwd=ROOT, env=env, check=False, capture_output=True)
        stats = json.loads(stats_path.read_text())
    save_json(TRACED, stats["function_hashes"])


def sample(paths: list[str], size: int, seed: int, total: bool = False) -> list[str]:
    """Per file, ``size`` more of its mutants drawn at random (a fixed seed) among those not
    yet in the sample, whatever their verdict: the union of such draws is a simple random
    sample of the file's mutants. ``total``: draw only what brings the file's sample (its
    drawn names that still exist) up to ``size``. Recorded in ``mutants/sample.json``; the
    names to run."""
    rng = random.Random(seed)
    drawn = load_json(SAMPLE)
    names = []
    for path in paths:
        codes = load_meta(path)["exit_code_by_key"]
        rest = sorted(k for k in codes if k not in drawn)
        more = max(0, size - (len(codes) - len(rest))) if total else size
        for name in rng.sample(rest, min(more, len(rest))):
            drawn[name] = seed
            if codes[name] in NOT_RUN:
                names.append(name)
    save_json(SAMPLE, drawn)
    return names


def run_mutmut(names: list[str], env: dict, children: int = 1) -> None:
    command = ["nice", "-n", "10", *MUTMUT, "run", "--max-children", str(children), *names]
    subprocess.run(command, cwd=ROOT, env=env, check=False)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", help="source files (default: all covered)")
    parser.add_argument("--fresh", action="store_true", help="re-test every mutant")
    parser.add_argument("--report-only", action="store_true", help="print the scores only")
    parser.add_argument("--sample", type=int, help="mutants drawn per file (seeded)")
    parser.add_argument("--seed", type=int, default=0, help="seed of --sample")
    parser.add_argument(
        "--sample-to", type=int, help="draw (seeded) until each file has this many drawn"
    )
    parser.add_argument("--children", type=int, default=1, help="mutants run at once")
    parser.add_argument(
        "--keep-survivors",
        action="store_true",
        help="with --sample: do not re-run the sample's survivors (mutmut still re-runs those "
        "of functions that new or changed tests call)",
    )
    parser.add_argument("--mutant", action="append", help="run this mutant (repeatable)")
    parser.add_argument(
        "--retrace",
        action="append",
        help="when covered files were left unmutated: re-trace only the tests under this "
        "path (repeatable; default every test)",
    )
    args = parser.parse_args(argv)
    paths = [str(Path(f)) for f in args.files] or list(MODULES)
    unknown = [p for p in paths if p not in MODULES]
    if unknown:
        print(f"not covered by the mutation configuration: {', '.join(unknown)}")
        return 2
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join([str(ROOT), str(Path(__file__).parent)]),
        PYTHONDONTWRITEBYTECODE="1",
        PYTEST_PLUGINS="mutation_order",  # fastest tests first in a mutant run
    )
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    if not args.report_only:
        generate(env, tuple(args.retrace or ("",)))
        record_first_verdicts(paths)
        names: list[str] = []
        if args.mutant:  # named mutants (their survivors forgotten first)
            for path in paths:
                reset(path, args.fresh, set(args.mutant))
            names += sorted(set(args.mutant))
        draw = args.sample if args.sample_to is None else args.sample_to
        if draw is not None:  # the sample's survivors again, and a new draw
            drawn = set(load_json(SAMPLE))
            if not args.keep_survivors or args.fresh:
                names += [n for p in paths for n in reset(p, args.fresh, drawn)]
            names += [  # drawn before, not yet run (a run stopped early)
                k
                for p in paths
                for k, c in load_meta(p)["exit_code_by_key"].items()
                if k in drawn and c in NOT_RUN
            ]
            names += sample(paths, draw, args.seed, total=args.sample_to is not None)
        if not args.mutant and draw is None:
            for path in paths:
                reset(path, args.fresh)
            names = [module_name(p) + ".*" for p in paths]
        if names:
            run_mutmut(sorted(set(names)), env, args.children)
    table, survivors = report(paths)
    print(table)
    if survivors:
        print(f"\n{len(survivors)} survivors neither killed nor listed in {EQUIVALENT.name}:")
        print("\n".join(survivors))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
