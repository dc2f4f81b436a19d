"""Plant the bugs of issue 19 one at a time and check that the suite catches each.

    python tests/mutation/planted.py [--only NAME]   (or `make planted`; not in CI)
    python tests/mutation/planted.py --mutant MUTMUT_NAME --tests PATH [PATH ...]

The six one-line bugs that the suite once let through, and the lever-arm sign flip that only
a degenerate-model test caught. Each is applied to a copy of the tree (the working tree is
never touched) and the tests named for it are run there; the bug counts as caught when they
fail. The code is found by its text anywhere under mountopt/, so the check survives files
being moved; a bug whose text no longer exists is reported as "code changed" (update the
entry). Exit code 1 if a planted bug is not caught.

``--mutant`` does the same for one mutant of a `make mutate` run (its changed line, from
``mutmut show``): the quick way to check that a new test kills a survivor without a mutmut
rerun.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Planted:
    name: str
    old: str
    new: str
    tests: tuple[str, ...]


BUGS = (
    Planted(
        "isolation window closed -> open (kernel)",
        "np.flatnonzero((freqs >= window[0]) & (freqs <= window[1]))",
        "np.flatnonzero((freqs > window[0]) & (freqs < window[1]))",
        ("tests/edges/test_isolation_edges.py",),
    ),
    Planted(
        "isolation ratio: below speed_range[0] -> up to speed_range[1]",
        "below = freqs[(freqs > 0.0) & (freqs < low)]",
        "below = freqs[(freqs > 0.0) & (freqs <= high)]",
        ("tests/edges/test_isolation_edges.py",),
    ),
    Planted(
        "isolation window closed -> open (batched engine of the search)",
        "iso_ok = ~np.any((freq >= lo) & (freq <= hi), axis=1)",
        "iso_ok = ~np.any((freq > lo) & (freq < hi), axis=1)",
        ("tests/edges/test_isolation_edges.py",),
    ),
    Planted(
        "symmetry: excitation-mirror check dropped",
        "if not _excitations_map(study.excitations, reflect, q, tol):\n            continue\n",
        "pass\n",
        ("tests/edges/test_symmetry_guards.py",),
    ),
    Planted(
        "symmetry: element-stiffness check dropped",
        "if not _same_axes(a.axes @ q, b.axes) or not np.allclose(a.stiffness, b.stiffness):",
        "if not _same_axes(a.axes @ q, b.axes):",
        ("tests/edges/test_symmetry_guards.py",),
    ),
    Planted(
        "statics: mount force R -> R^T",
        'force = np.einsum("sa,sab->sb", stiffness * deformation, axes)',
        'force = np.einsum("sa,sba->sb", stiffness * deformation, axes)',
        ("tests/edges/test_static_equilibrium.py", "tests/dynamics/test_closed_form.py"),
    ),
    Planted(
        "assembly: lever-arm sign flipped",
        "+= -sign * axes[rows] @ skew_r",
        "+= sign * axes[rows] @ skew_r",
        ("tests/dynamics/test_closed_form.py",),
    ),
)

#: Tests that fail on purpose until the bug they found is fixed (see tests/README.md).
KNOWN_FAILING = (
    "tests/edges/test_static_equilibrium.py::test_a_mechanism_under_gravity_gets_no_false_equilibrium",
)


def locate(text: str, tree: Path) -> Path | None:
    hits = [p for p in (tree / "mountopt").rglob("*.py") if text in p.read_text()]
    return hits[0] if len(hits) == 1 else None


def copy_tree(target: Path) -> None:
    for name in ("mountopt", "tests", "problems", "catalogs"):
        shutil.copytree(ROOT / name, target / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy2(ROOT / "pyproject.toml", target / "pyproject.toml")


def check(bug: Planted) -> str:
    with tempfile.TemporaryDirectory(prefix="planted-") as tmp:
        tree = Path(tmp)
        copy_tree(tree)
        path = locate(bug.old, tree)
        if path is None:
            return "code changed"
        path.write_text(path.read_text().replace(bug.old, bug.new, 1))
        deselect = [arg for test in KNOWN_FAILING for arg in ("--deselect", test)]
        command = ["nice", "-n", "10", sys.executable, "-m", "pytest", "-q", "-x",
                   "-p", "no:cacheprovider", *deselect, *bug.tests]  # fmt: skip
        env = dict(os.environ, PYTHONPATH=str(tree), PYTHONDONTWRITEBYTECODE="1")
        run = subprocess.run(command, cwd=tree, env=env, capture_output=True, text=True)
        if run.returncode == 1:
            failed = [ln for ln in run.stdout.splitlines() if ln.startswith("FAILED")]
            return "caught by " + (failed[0].split(" ")[1] if failed else "a failing test")
        if run.returncode == 0:
            return "NOT CAUGHT"
        return f"error (pytest exit {run.returncode}): {run.stdout[-300:]}"


def mutant_bug(name: str, tests: list[str]) -> Planted:
    """The one-line change of a mutmut mutant as a planted bug."""
    sys.path.insert(0, str(Path(__file__).parent))
    from mutate import diff_of  # the driver's reading of `mutmut show`

    removed, added = diff_of(name)
    return Planted(name, removed, added, tuple(tests))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="run the bugs whose name contains this text")
    parser.add_argument("--mutant", action="append", help="a mutmut mutant name (repeatable)")
    parser.add_argument("--tests", nargs="+", default=["tests/edges", "tests/dynamics"])
    args = parser.parse_args(argv)
    bugs = [mutant_bug(m, args.tests) for m in args.mutant] if args.mutant else BUGS
    missed = 0
    for bug in bugs:
        if args.only and args.only not in bug.name:
            continue
        verdict = check(bug)
        missed += verdict == "NOT CAUGHT"
        print(f"{bug.name}: {verdict}", flush=True)
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
