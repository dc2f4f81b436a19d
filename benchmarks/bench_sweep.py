"""``mountopt sweep`` against a naive per-design loop, screen rate, memory, both cores.

A single-body 1800 kg machine on 7 mounts, each choosing among 5 catalogue types (78 125
designs; stiffness graded ×1.4, load ratings and prices growing with it), objective
``transmissibility`` over 22–60 Hz (101 speeds), one excitation. Every figure is measured in
this run:

1. **competent baseline** (the reference): per design, build the model (``build_study``),
   assemble, ``scipy.linalg.eigh``, the static solve, and the 101 speeds as one stacked
   ``numpy.linalg.solve``; timed on 500 designs and extrapolated;
   **naive loop** (second baseline): per design, build the model (``build_study``), assemble
   (``mountopt.dynamics.assemble``), ``scipy.linalg.eigh`` of (C, M), static solve
   (``scipy.linalg.solve``), then the floor force by one ``scipy.linalg.solve`` per speed;
   timed on 500 designs spread over the space and extrapolated to 78 125;
2. **sweep**: ``mountopt.sweep.run_sweep`` to a Parquet file, in-process, including building
   the evaluator, every response, the table and the atomic file writes; also the whole CLI as a
   subprocess (interpreter start-up and imports included);
3. **screen**: the eigen + static screen alone (``LayoutEvaluator.screen``) and a
   ``--responses none`` sweep of the cost variant (screen + table + files);
4. **memory**: peak RSS of screen-only in-process CLI sweeps of 10⁵, 10⁶ and 10⁷ designs
   (7 mounts × 10 types, ``--limit``), each in a fresh process;
5. **both cores**: ``--workers 1`` against ``--workers 2`` (and Dask ``--scheduler local``);
6. **response method**: modal sum against batched direct solve at 6, 18 and 30 coordinates.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--quick]`` (``--quick`` skips the 10⁷ run).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.linalg

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import instances  # noqa: E402

from mountopt.analysis import build_study  # noqa: E402
from mountopt.dynamics import assemble  # noqa: E402
from mountopt.optimize import design_space  # noqa: E402
from mountopt.optimize.evaluate import SPEED_POINTS, LayoutEvaluator  # noqa: E402
from mountopt.sweep import run_sweep  # noqa: E402

LONG = 400_000  # designs of the both-cores run with responses


def problem(n_types: int = 5, objective: str = "transmissibility", loss: float = 0.0):
    """The benchmark's single body on 7 mounts (``instances.single_body``)."""
    return instances.load(instances.single_body(7, n_types, objective=objective, loss=loss))


def write_toml(folder: Path, n_types: int, objective: str) -> Path:
    """The same problem as files, for the CLI runs."""
    data = instances.single_body(7, n_types, objective=objective)
    return instances.write_files(folder, data, f"bench-{n_types}-{objective}")


def _force_operators(model):
    """Σ_s R_sᵀ k_s(1 + iη_s) G_s and Σ_s R_sᵀ b_s G_s: the total floor force per coordinate."""
    jac = model.element_jacobians
    mounts = [s for s, e in enumerate(model.elements) if e.is_mount]
    pk = sum(
        model.elements[s].axes.T
        @ (
            (model.elements[s].stiffness * (1 + 1j * model.elements[s].loss_factor))[:, None]
            * jac[s, :3]
        )
        for s in mounts
    )
    pb = sum(
        model.elements[s].axes.T @ (model.elements[s].damping[:, None] * jac[s, :3]) for s in mounts
    )
    return pk, pb


def competent(prob, ids: np.ndarray) -> tuple[float, np.ndarray]:
    """The competent per-design baseline: seconds per design and T of each sampled design.

    Per design: build the model (``build_study``), assemble, ``scipy.linalg.eigh(C, M)``,
    the static solve, then the 101 speeds as one stacked ``numpy.linalg.solve`` and the
    floor force of all speeds by one vectorised product (no Python loop over speeds).
    """
    space = design_space(prob)
    speed = prob.operation.speed_range
    omega = 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
    w = omega[:, None, None]
    out_t = []
    start = time.perf_counter()
    for flat in ids:
        groups = np.array(np.unravel_index(flat, space.group_sizes))
        study = build_study(prob, types=space.types_of(groups))
        model = study.model
        mats = assemble(model)
        scipy.linalg.eigh(mats.stiffness, mats.mass, eigvals_only=True)
        scipy.linalg.solve(mats.stiffness, model.gravity_load(), assume_a="pos")
        z = mats.stiffness + 1j * mats.hysteretic - w**2 * mats.mass + 1j * w * mats.damping
        pk, pb = _force_operators(model)
        worst = 0.0
        for e in study.excitations:
            load = model.point_load(e.body, e.point, e.force).astype(complex)
            x = np.linalg.solve(z, np.broadcast_to(load, z.shape[:-1])[..., None])[..., 0]
            force = x @ pk.T + 1j * omega[:, None] * (x @ pb.T)
            worst = max(worst, float(np.linalg.norm(force, axis=1).max()) / e.amplitude)
        out_t.append(worst)
    return (time.perf_counter() - start) / len(ids), np.array(out_t)


def naive(prob, ids: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Seconds per design, T and lowest frequency of each sampled design."""
    space = design_space(prob)
    speed = prob.operation.speed_range
    omega = 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
    out_t, out_f = [], []
    start = time.perf_counter()
    for flat in ids:
        study = build_study(prob, types=space.types_of(np.array(np.unravel_index(flat, [5] * 7))))
        model = study.model
        mats = assemble(model)
        w2 = scipy.linalg.eigh(mats.stiffness, mats.mass, eigvals_only=True)
        scipy.linalg.solve(mats.stiffness, model.gravity_load(), assume_a="pos")
        pk, pb = _force_operators(model)
        worst = 0.0
        for e in study.excitations:
            load = model.point_load(e.body, e.point, e.force)
            for om in omega:
                x = scipy.linalg.solve(mats.dynamic_stiffness(om), load)
                worst = max(worst, float(np.linalg.norm((pk + 1j * om * pb) @ x)) / e.amplitude)
        out_t.append(worst)
        out_f.append(np.sqrt(max(w2[0], 0.0)) / (2 * np.pi))
    return (time.perf_counter() - start) / len(ids), np.array(out_t), np.array(out_f)


def cli(args: list[str]) -> tuple[float, float]:
    """Wall time [s] and peak RSS [MB] of one CLI run in a fresh process."""
    code = (
        "import resource, sys, time\n"
        "t = time.perf_counter()\n"
        "from mountopt.cli import app\n"
        "try:\n"
        f"    app({args!r})\n"
        "except SystemExit as e:\n"
        "    assert not e.code, e.code\n"
        "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True
    )
    seconds, rss_kb = done.stdout.strip().splitlines()[-1].split()
    return float(seconds), float(rss_kb) / 1024


def main() -> None:
    quick = "--quick" in sys.argv
    core = "--core" in sys.argv  # only the baselines, the sweeps and the screen rate
    prob = problem()
    space = design_space(prob)
    total = space.size
    print(f"problem: 1 body, 7 free mounts x 5 types = {total:,} designs, 6 coordinates\n")

    sample = np.linspace(0, total - 1, 500).astype(np.int64)
    per_competent, t_competent = competent(prob, sample)
    competent_total = per_competent * total
    print(
        f"competent baseline (stacked solve of the 101 speeds): {1e3 * per_competent:.2f} "
        f"ms/design on 500 designs → {competent_total:,.0f} s for all (extrapolated)"
    )
    per_design, t_naive, f_naive = naive(prob, sample)
    naive_total = per_design * total
    print(
        f"naive loop: {1e3 * per_design:.2f} ms/design ({1 / per_design:,.0f} designs/s) on "
        f"500 designs → {naive_total:,.0f} s for all (extrapolated)"
    )
    from mountopt.batch import compiled

    if compiled.available:
        start = time.perf_counter()
        run_sweep(prob, limit=200, load=False)  # compiles (or loads the cached) kernel
        print(
            f"compiled kernel warm-up (first use compiles, later runs load the cache): "
            f"{time.perf_counter() - start:.1f} s"
        )

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        start = time.perf_counter()
        run = run_sweep(prob, tmp / "bench.parquet", load=True)
        t_sweep = time.perf_counter() - start
        table = run.table.to_pandas().set_index("design")
        rows = table.loc[sample]
        diff_t = np.max(np.abs(rows["transmissibility"].to_numpy() - t_naive) / t_naive)
        diff_f = np.max(np.abs(rows["f1_hz"].to_numpy() - f_naive) / f_naive)
        diff_c = np.max(np.abs(rows["transmissibility"].to_numpy() - t_competent) / t_competent)
        print(
            f"sweep (library, in-process, to Parquet): {t_sweep:.2f} s = "
            f"{total / t_sweep:,.0f} designs/s → {competent_total / t_sweep:.1f}× the competent "
            f"baseline, {naive_total / t_sweep:.0f}× the naive loop (max rel. diff. T "
            f"{max(diff_t, diff_c):.1e}, f1 {diff_f:.1e}; "
            f"{int(table['feasible'].sum()):,} feasible)"
        )
        path = write_toml(tmp, 5, "transmissibility")
        t_cli1, rss1 = cli(["sweep", str(path), "--out", str(tmp / "c1.parquet"), "--quiet"])
        print(
            f"sweep (CLI subprocess, --workers 1): {t_cli1:.2f} s incl. imports → "
            f"{competent_total / t_cli1:.1f}× the competent baseline, "
            f"{naive_total / t_cli1:.0f}× the naive loop; peak RSS {rss1:.0f} MB"
        )
        t_cli2, rss2 = cli(
            ["sweep", str(path), "--out", str(tmp / "c2.parquet"), "--quiet", "--workers", "2"]
        )
        print(
            f"sweep (CLI subprocess, --workers 2): {t_cli2:.2f} s → {t_cli1 / t_cli2:.2f}× "
            f"--workers 1; peak RSS of the parent {rss2:.0f} MB"
        )
        t_dask, _ = cli(
            [
                "sweep",
                str(path),
                "--out",
                str(tmp / "c3.parquet"),
                "--quiet",
                "--workers",
                "2",
                "--scheduler",
                "local",
            ]
        )
        print(
            f"sweep (CLI subprocess, Dask LocalCluster, 2 workers): {t_dask:.2f} s → "
            f"{t_cli1 / t_dask:.2f}× --workers 1"
        )

        # eigen + static screen alone
        evaluator = LayoutEvaluator(space)
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1, user_api="blas"):
            best = np.inf
            for _ in range(3):
                start = time.perf_counter()
                for first in range(0, total, 10_000):
                    ids = np.arange(first, min(first + 10_000, total))
                    evaluator.screen(np.stack(np.unravel_index(ids, space.group_sizes), axis=1))
                best = min(best, time.perf_counter() - start)
        print(
            f"eigen + static screen alone (LayoutEvaluator.screen, chunks of 10 000): "
            f"{total / best:,.0f} designs/s"
        )
        cost = problem(objective="cost")
        start = time.perf_counter()
        run_sweep(cost, tmp / "screen.parquet", responses="none", load=False)
        t_screen = time.perf_counter() - start
        print(
            f"screen-only sweep (--responses none, cost objective, table + files): "
            f"{total / t_screen:,.0f} designs/s"
        )
        t_screen2, _ = cli(
            [
                "sweep",
                str(write_toml(tmp, 5, "cost")),
                "--out",
                str(tmp / "s2.parquet"),
                "--quiet",
                "--responses",
                "none",
                "--workers",
                "2",
            ]
        )
        print(
            f"screen-only sweep, CLI --workers 2: {total / t_screen2:,.0f} designs/s incl. start-up"
        )

        if core:
            return
        # memory: screen-only sweeps of growing size, same chunk size
        big = write_toml(tmp, 10, "cost")
        sizes = [10**5, 10**6] + ([] if quick else [10**7])
        base = ["sweep", str(big), "--quiet", "--responses", "none"]
        for n in sizes:
            out = tmp / f"m{n}.parquet"
            seconds, rss = cli([*base, "--out", str(out), "--limit", str(n)])
            size = out.stat().st_size / 1e6
            print(
                f"memory: {n:>10,} designs screen-only, in-process: {seconds:7.1f} s "
                f"({n / seconds:,.0f} designs/s incl. start-up), peak RSS {rss:.0f} MB, "
                f"file {size:,.0f} MB"
            )
            out.unlink()
        n = sizes[-1]
        out = tmp / "w2.parquet"
        seconds2, rss2 = cli([*base, "--out", str(out), "--limit", str(n), "--workers", "2"])
        print(
            f"both cores: {n:,} designs screen-only with --workers 2: {seconds2:.1f} s "
            f"({n / seconds2:,.0f} designs/s) → {seconds / seconds2:.2f}× in-process; "
            f"peak RSS of the parent {rss2:.0f} MB"
        )
        out.unlink()
        # both cores on a longer sweep with every response (start-up amortised)
        full = write_toml(tmp, 10, "transmissibility")
        base = ["sweep", str(full), "--quiet", "--limit", str(LONG)]
        t1, _ = cli([*base, "--out", str(tmp / "r1.parquet")])
        t2, _ = cli([*base, "--out", str(tmp / "r2.parquet"), "--workers", "2"])
        print(
            f"both cores: {LONG:,} designs with responses: --workers 1 {t1:.1f} s "
            f"({LONG / t1:,.0f} designs/s), --workers 2 {t2:.1f} s ({LONG / t2:,.0f} designs/s) "
            f"→ {t1 / t2:.2f}×"
        )

    # modal sum against direct solve
    print()
    cases = [("7 x 5 single body (6 coordinates)", prob)]
    import mountopt

    cases.append(
        ("compressor skid (18)", mountopt.load_problem(ROOT / "problems" / "compressor-skid.toml"))
    )
    cases.append(
        ("lathe-select (30)", mountopt.load_problem(ROOT / "problems" / "lathe-select.toml"))
    )
    cases.append(("7 x 5 with loss factor 0.1 (complex, 6)", problem(loss=0.1)))
    from threadpoolctl import threadpool_limits

    for label, p in cases:
        sp = design_space(p)
        ev = LayoutEvaluator(sp)
        count = min(sp.size, 2000 if ev.model.n_dofs <= 6 else 400)
        ids = np.arange(count)
        groups = np.stack(np.unravel_index(ids, sp.group_sizes), axis=1)
        screen = ev.screen(groups)
        rates = {}
        with threadpool_limits(1, user_api="blas"):
            for method in ("modal", "direct"):
                best = np.inf
                for _ in range(2):
                    start = time.perf_counter()
                    ev.responses(screen=screen, method=method)
                    best = min(best, time.perf_counter() - start)
                rates[method] = count / best
            start = time.perf_counter()
            ev.responses(groups[: min(count, 200)])
            rates["evaluator"] = min(count, 200) / (time.perf_counter() - start)
        print(
            f"responses, {label}: modal {rates['modal']:,.0f}/s, direct "
            f"{rates['direct']:,.0f}/s, LayoutEvaluator.responses {rates['evaluator']:,.0f}/s "
            f"→ auto = {ev.kernel.method_for('auto')}"
        )


if __name__ == "__main__":
    main()
