"""Mutation testing of the kernel and the optimiser with mutmut (`make mutate`; not in CI).

    python tests/mutation/mutate.py [FILE ...] [--fresh] [--report-only] [--sample N [--seed S]]

FILE: source files to mutate (default: every module of ``MODULES`` below). The run is
incremental: mutmut keeps its verdicts in ``mutants/`` and re-tests only the mutants of
functions that changed; this driver also re-tests the survivors of the files asked for (a new
test may kill them) unless ``--report-only``. ``--fresh`` forgets every verdict of those files.

``--sample N`` runs, per file, N of its mutants drawn at random with a fixed seed (``--seed``,
default 0) among those without a verdict: for a module too large to finish in the time at
hand. The report then says "sampled" and counts the mutants not run; a sample's score is not
the module's.

Each mutant runs only the tests that call the mutated function (mutmut's stats run finds
them), in a forked child, niced, one at a time (the machine's 2 cores are shared).

The report gives, per module, mutants, killed, survivors, those of the survivors listed in
``equivalent.toml`` (with the reason each cannot change behaviour) and the score
killed / (mutants − equivalent). A survivor that is neither killed nor listed is printed
with its diff: kill it with a test, or list it with a reason.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MUTANTS = ROOT / "mutants"
MUTMUT = [sys.executable, "-m", "mutmut"]
EQUIVALENT = Path(__file__).with_name("equivalent.toml")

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
    "mountopt/batch/engine.py",
    "mountopt/batch/layout.py",
    "mountopt/batch/modes.py",
    "mountopt/batch/responses.py",
    "mountopt/batch/statics.py",
    "mountopt/batch/tolerance.py",
    "mountopt/optimize/discrete.py",
    "mountopt/optimize/evaluate.py",
)

#: mutmut's exit codes of a mutant whose tests failed, or ran out of their CPU-time limit (a
#: multiple of the clean run's, so the load does not cause it: mutmut counts it as killed).
KILLED = {1, 3, 24, -24, 36, 152, 255}
NO_TESTS = {5, 33}  # no selected test calls the mutated function: counted as surviving
SURVIVED = 0
NOT_RUN = {None, 2}


def module_name(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".")


def load_meta(path: str) -> dict:
    meta = MUTANTS / (path + ".meta")
    return json.loads(meta.read_text()) if meta.exists() else {"exit_code_by_key": {}}


def reset(path: str, fresh: bool) -> list[str]:
    """Forget the survivors (or, fresh, every verdict) of one file, so they run again; their
    names."""
    meta_path = MUTANTS / (path + ".meta")
    if not meta_path.exists():
        return []
    meta = json.loads(meta_path.read_text())
    codes = meta["exit_code_by_key"]
    names = []
    for key, code in codes.items():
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


def equivalents() -> dict[tuple[str, str, str], str]:
    data = tomllib.loads(EQUIVALENT.read_text()) if EQUIVALENT.exists() else {}
    table = {}
    for entry in data.get("equivalent", []):
        added = entry["added"] if isinstance(entry["added"], list) else [entry["added"]]
        for one in added:
            table[(entry["module"], entry["removed"], one)] = entry["reason"]
    return table


def report(paths: list[str]) -> tuple[str, list[str]]:
    """Markdown table of the scores and the list of unexplained survivors."""
    known = equivalents()
    rows = ["| module | mutants | killed | survived | equivalent | not run | score |",
            "|---|---:|---:|---:|---:|---:|---:|"]  # fmt: skip
    open_survivors = []
    for path in paths:
        codes = load_meta(path)["exit_code_by_key"]
        if not codes:
            continue
        killed = sum(c in KILLED for c in codes.values())
        not_run = sum(c in NOT_RUN for c in codes.values())
        survivors = [k for k, c in codes.items() if c not in KILLED and c not in NOT_RUN]
        equivalent = 0
        for name in survivors:
            removed, added = diff_of(name)
            if (path, removed, added) in known:
                equivalent += 1
            else:
                why = " (no selected test calls it)" if codes[name] in NO_TESTS else ""
                open_survivors.append(f"{name}{why}\n    - {removed}\n    + {added}")
        judged = len(codes) - not_run - equivalent
        score = f"{100.0 * killed / judged:.1f} %" if judged else "–"
        run = "full" if not not_run else f"sampled, {len(codes) - not_run} of {len(codes)}"
        rows.append(
            f"| `{path}` | {len(codes)} | {killed} | {len(survivors)} | {equivalent} | "
            f"{not_run} | {score} ({run}) |"
        )
    return "\n".join(rows), open_survivors


def generate(env: dict) -> None:
    """Create the mutants and the stats (which test calls which function) if not yet there.

    mutmut does both at the start of every run; a run asked for a mutant name that matches
    nothing stops right after them (it then exits with an assertion: expected here).
    """
    if (
        all((MUTANTS / (p + ".meta")).exists() for p in MODULES)
        and (MUTANTS / "mutmut-stats.json").exists()
    ):
        return
    command = ["nice", "-n", "10", *MUTMUT, "run", "--max-children", "1", "no_such_mutant_*"]
    subprocess.run(command, cwd=ROOT, env=env, check=False, capture_output=True)


def sample(paths: list[str], size: int, seed: int, again: set[str]) -> list[str]:
    """Per file, ``size`` of its mutants never run (not in ``again``), drawn with a fixed
    seed."""
    rng = random.Random(seed)
    names = []
    for path in paths:
        codes = load_meta(path)["exit_code_by_key"]
        open_names = sorted(k for k, c in codes.items() if c in NOT_RUN and k not in again)
        names += rng.sample(open_names, min(size, len(open_names)))
    return names


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", help="source files (default: all covered)")
    parser.add_argument("--fresh", action="store_true", help="re-test every mutant")
    parser.add_argument("--report-only", action="store_true", help="print the scores only")
    parser.add_argument("--sample", type=int, help="mutants drawn per file (seeded)")
    parser.add_argument("--seed", type=int, default=0, help="seed of --sample")
    args = parser.parse_args(argv)
    paths = [str(Path(f)) for f in args.files] or list(MODULES)
    unknown = [p for p in paths if p not in MODULES]
    if unknown:
        print(f"not covered by the mutation configuration: {', '.join(unknown)}")
        return 2
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONDONTWRITEBYTECODE="1")
    if not args.report_only:
        if args.sample is not None:
            generate(env)
        again = [name for path in paths for name in reset(path, args.fresh)]
        names = [module_name(p) + ".*" for p in paths]
        if args.sample is not None:  # the survivors and fresh ones asked for again, and a sample
            names = again + sample(paths, args.sample, args.seed, set(again))
        command = ["nice", "-n", "10", *MUTMUT, "run", "--max-children", "1", *names]
        subprocess.run(command, cwd=ROOT, env=env, check=False)
    table, survivors = report(paths)
    print(table)
    if survivors:
        print(f"\n{len(survivors)} survivors neither killed nor listed in {EQUIVALENT.name}:")
        print("\n".join(survivors))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
