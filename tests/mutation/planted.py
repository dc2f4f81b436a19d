"""Plant the bugs of issue 19 one at a time and check that the suite catches each.

    python tests/mutation/planted.py [--set issue|fresh|all] [--only NAME]
                                     (or `make planted`: every set; not in CI)
    python tests/mutation/planted.py --mutant MUTMUT_NAME --tests PATH [PATH ...]

Set ``issue``: the six one-line bugs that the suite once let through, and the lever-arm sign
flip that only a degenerate-model test caught. Set ``fresh`` (:data:`FRESH`): a second round
of realistic one-line bugs across the kernel, the batched engine, the search's bounds and
cuts, symmetry and Pareto. Each is applied to a copy of the tree (the working tree is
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
    module: str | None = None  # the file (a mutmut mutant's), when the text is not unique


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
        "iso_ok &= ~np.any((freq >= lo) & (freq <= hi), axis=1)",
        "iso_ok &= ~np.any((freq > lo) & (freq < hi), axis=1)",
        ("tests/edges/test_isolation_edges.py",),
    ),
    Planted(
        "symmetry: excitation-mirror check dropped",
        "_loads_map(_force_loads(evaluator), t)\n        and _point_map(evaluator, t, q)",
        "_point_map(evaluator, t, q)",
        # with the sampled confirmation on, the guard rejects the false mirror anyway: the
        # data check alone is seen with samples=0 (test_symmetry_units.py)
        ("tests/edges/test_symmetry_guards.py", "tests/edges/test_symmetry_units.py"),
    ),
    Planted(
        "symmetry: element-stiffness check dropped (fixed stiffness C0)",
        "for matrix in (layout.mass, layout.c0, layout.b0, layout.h0):",
        "for matrix in (layout.mass, layout.b0, layout.h0):",
        ("tests/edges/test_symmetry_guards.py", "tests/edges/test_symmetry_units.py"),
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

#: Where each fresh bug is tested: the module's own tests and the edge tests.
KERNEL = ("tests/dynamics", "tests/edges")
BATCH = ("tests/batch", "tests/edges/test_isolation_edges.py")
SEARCH = (
    "tests/edges/test_search_ranked.py",
    "tests/edges/test_symmetry_canonical.py",
    "tests/optimize/test_solve.py",
    "tests/optimize/test_symmetry.py",
    "tests/edges/test_symmetry_units.py",
)
SYM = (
    "tests/edges/test_symmetry_units.py",
    "tests/edges/test_symmetry_guards.py",
    "tests/optimize/test_symmetry.py",
    "tests/edges/test_symmetry_canonical.py",
)
PARETO = ("tests/edges/test_pareto_edges.py", "tests/sweep/test_pareto.py")

#: The second round (issue 19, "Done when"): fresh realistic one-line bugs, not the six above,
#: across the kernel, the batched engine, the search's bounds and cuts, symmetry and Pareto.
FRESH = (
    Planted(
        "assembly: lever arm from the origin, not the body's centre of gravity",
        "r = positions[rows] - cogs[body]",
        "r = positions[rows]",
        KERNEL,
    ),
    Planted(
        "assembly: hysteretic matrix from the viscous damping, not the stiffness",
        "loss = np.array([e.loss_factor6 for e in elements]).reshape(-1, 6) * stiffness",
        "loss = np.array([e.loss_factor6 for e in elements]).reshape(-1, 6) * damping",
        KERNEL,
    ),
    Planted(
        "modes: modal constant a_r without the factor 2 of 2 lambda_r u^T M u",
        "modal_constants = 2.0 * eigenvalues * np.einsum",
        "modal_constants = eigenvalues * np.einsum",
        KERNEL,
    ),
    Planted(
        "modes: damping ratio sign flipped",
        "np.divide(-self.eigenvalues.real, mag",
        "np.divide(self.eigenvalues.real, mag",
        KERNEL,
    ),
    Planted(
        "response: viscous mount force in phase with the deformation (i dropped)",
        "dynamic = local_stiffness + 1j * omega[..., None] * element.damping",
        "dynamic = local_stiffness + omega[..., None] * element.damping",
        KERNEL,
    ),
    Planted(
        "response: modal sum with the conjugate pole weight",
        "w_imag = -imag * scale",
        "w_imag = imag * scale",
        KERNEL,
    ),
    Planted(
        "statics: compression sign flipped (extension counted as compression)",
        "return -self.deformation[:, 1]",
        "return self.deformation[:, 1]",
        KERNEL,
    ),
    Planted(
        "batch: load range met when any mount is within its rating",
        "load_ok = np.all((state.load >= limits[..., 0]) & (state.load <= limits[..., 1]), axis=1)",
        "load_ok = np.any((state.load >= limits[..., 0]) & (state.load <= limits[..., 1]), axis=1)",
        BATCH,
    ),
    Planted(
        "batch: isolation ratio inverted (below / low)",
        "low / np.where(below > 0, below, 1)",
        "np.where(below > 0, below, 1) / low",
        BATCH,
    ),
    Planted(
        "batch: one frequency too many zeroed as a free motion (< -> <=)",
        "freq[np.arange(freq.shape[1])[None, :] < free_count[:, None]] = 0.0",
        "freq[np.arange(freq.shape[1])[None, :] <= free_count[:, None]] = 0.0",
        BATCH,
    ),
    Planted(
        "batch: frequency tables read at omega [rad/s] instead of f [Hz]",
        "freq = (omega[rows, modes] / (2 * np.pi))[:, None]",
        "freq = omega[rows, modes][:, None]",
        BATCH,
    ),
    Planted(
        "batch: static load from the nominal, not the secant, stiffness",
        "load = k_static[..., 1] * compression",
        "load = k_nominal[..., 1] * compression",
        BATCH,
    ),
    Planted(
        "search: frequency cut on overlap with the window, not containment",
        "cut |= np.any((lam_lo >= w0) & (lam_hi <= w1), axis=1)",
        "cut |= np.any((lam_hi >= w0) & (lam_lo <= w1), axis=1)",
        SEARCH,
    ),
    Planted(
        "search: window in rad/s compared with eigenvalues in (rad/s)^2",
        "return (2 * np.pi * np.asarray(windows, dtype=float)) ** 2",
        "return 2 * np.pi * np.asarray(windows, dtype=float)",
        SEARCH,
    ),
    Planted(
        "search: cost cut also cuts ties (> -> >=, margin dropped)",
        "return bound > threshold * (1 + 2 * TIE)",
        "return bound >= threshold",
        SEARCH,
    ),
    Planted(
        "search: children labelled in the wrong order (repeat for tile)",
        "children = np.hstack([children, np.tile(np.arange(size), len(nodes))[:, None]])",
        "children = np.hstack([children, np.repeat(np.arange(size), len(nodes))[:, None]])",
        SEARCH,
    ),
    Planted(
        "search: threshold is the best, not the keep-th best, objective",
        "local = self.ranked[keep - 1][0] if len(self.ranked) >= keep else np.inf",
        "local = self.ranked[0][0] if len(self.ranked) >= keep else np.inf",
        SEARCH,
    ),
    Planted(
        "search: leaf bound cuts ties (> -> >=, margin dropped)",
        "out[self.objective] = min(out[self.objective], threshold * (1 + 2 * TIE))",
        "out[self.objective] = min(out[self.objective], threshold)",
        SEARCH,
    ),
    Planted(
        "search: softest completion uses the stiffest candidate (min -> max)",
        "self.k_lo[g][:, : self.sizes[i]].min(axis=1)",
        "self.k_lo[g][:, : self.sizes[i]].max(axis=1)",
        SEARCH,
    ),
    Planted(
        "symmetry: self-mirrored designs not canonical (>= -> >)",
        "keep &= value >= 0",
        "keep &= value > 0",
        SYM,
    ),
    Planted(
        "symmetry: rotations mapped as vectors, not pseudo-vectors",
        "signs = np.concatenate([np.diag(q), -np.diag(q)])",
        "signs = np.concatenate([np.diag(q), np.diag(q)])",
        SYM,
    ),
    Planted(
        "symmetry: group not closed under composition (half turn missing)",
        "frontier.append(tuple(np.array(p)[list(other)]))",
        "pass",
        SYM,
    ),
    Planted(
        "symmetry: floor-wave travel-time check dropped",
        "if not _close(delays, delays[mount_perm], np.abs(delays).max(initial=0.0) + 1e-12):",
        "if False:",
        SYM,
    ),
    Planted(
        "pareto: domination needs better in every objective (any -> all)",
        "out |= np.any(np.all(no_worse, axis=2) & np.any(better, axis=2), axis=1)",
        "out |= np.any(np.all(no_worse, axis=2) & np.all(better, axis=2), axis=1)",
        PARETO,
    ),
    Planted(
        "pareto: streaming front keeps rows with one missing objective (all -> any)",
        "rows = rows[np.all(np.isfinite(values), axis=1)]",
        "rows = rows[np.any(np.isfinite(values), axis=1)]",
        PARETO,
    ),
)

#: Tests that fail on purpose until the bug they found is fixed (see tests/README.md).
KNOWN_FAILING: tuple[str, ...] = ()


def locate(text: str, tree: Path, module: str | None = None) -> Path | None:
    """The one file holding ``text`` (once, when ``module`` names the file to look in)."""
    if module is not None:
        path = tree / module
        return path if path.exists() and path.read_text().count(text) == 1 else None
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
        path = locate(bug.old, tree, bug.module)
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
    module = name.split(".x", 1)[0].replace(".", "/") + ".py"  # mountopt.a.b.x_f__mutmut_1
    return Planted(name, removed, added, tuple(tests), module)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", choices=("issue", "fresh", "all"), default="all")
    parser.add_argument("--only", help="run the bugs whose name contains this text")
    parser.add_argument("--mutant", action="append", help="a mutmut mutant name (repeatable)")
    parser.add_argument(
        "--tests",
        nargs="+",
        help="tests to run instead (default: each bug's; mutants: edges, dynamics)",
    )
    args = parser.parse_args(argv)
    sets = {"issue": BUGS, "fresh": FRESH, "all": BUGS + FRESH}
    tests = args.tests or ["tests/edges", "tests/dynamics"]
    bugs = [mutant_bug(m, tests) for m in args.mutant] if args.mutant else sets[args.set]
    if args.tests and not args.mutant:
        bugs = [Planted(b.name, b.old, b.new, tuple(args.tests)) for b in bugs]
    missed = 0
    for bug in bugs:
        if args.only and args.only not in bug.name:
            continue
        verdict = check(bug)
        # a bug whose line is no longer in the code tests nothing: update its entry
        missed += verdict in ("NOT CAUGHT", "code changed")
        print(f"{bug.name}: {verdict}", flush=True)
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
