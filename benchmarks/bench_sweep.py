"""``mountopt sweep`` against a competent per-design baseline, screen rate, memory, both cores.

A single-body 1800 kg machine on 7 mounts, each choosing among 5 catalogue types (78 125
designs; stiffness graded ×1.4, load ratings and prices growing with it), objective
``transmissibility`` over 22–60 Hz (101 speeds), one excitation. Every figure is measured in
this run, as wall time and as CPU time of the process doing the work (``time.process_time``;
``RUSAGE_CHILDREN`` for the CLI subprocesses): on a machine shared with other sessions the
wall time of each measurement depends on the load at that moment, the CPU time far less, so
the CPU-time ratios are the ones to compare across runs. Everything runs with one BLAS thread
(``threadpoolctl`` in this process; the CLI pins its own).

1. **competent baseline** (the reference): per design, build the model (``build_study``),
   assemble, ``scipy.linalg.eigh``, the static solve, and the 101 speeds as one stacked
   ``numpy.linalg.solve``; timed on 500 designs and extrapolated;
   **naive loop** (second baseline): the same with one ``scipy.linalg.solve`` per speed;
2. **sweep, CLI**: the whole ``mountopt sweep`` as a fresh subprocess, timed from outside
   (interpreter start-up, imports, loading the problem, the compiled kernel, every response,
   the table and the atomic file writes): **cold** with an empty numba cache directory of its
   own (``NUMBA_CACHE_DIR``: the kernel is compiled), then **warm** (the cache is loaded), then
   the **first run after install** (a fresh cache filled by ``compiled.warm_up``, as ``make``
   does), the ``floor_force`` variant warm, and ``mountopt --help`` alone (start-up); then
   ``run_sweep`` in-process;
3. **screen**: the eigen + static screen alone (``BatchEvaluator.screen``, every frequency by
   ``eigvalsh``) and the verdict screen (``screen(frequencies=False)``: isolation by Sylvester's
   inertia, :mod:`mountopt.batch.inertia`) against the competent per-design screen (build,
   assemble, ``eigh``, static solve), and a
   ``--responses none`` sweep of the cost variant (screen + table + files);
4. **memory**: peak RSS of screen-only CLI sweeps of 10⁵, 10⁶ and 10⁷ designs
   (7 mounts × 10 types, ``--limit``), each in a fresh process;
5. **both cores**: ``--workers 1`` against ``--workers 2`` (and Dask ``--scheduler local``);
   ``--workers`` alone runs :func:`workers_block`: CLI and in-process sweeps of 78 125,
   400 000 and 10⁶ designs with one and two workers, alternated, the median of the repeats,
   against the ceiling of the machine at that moment (two independent one-worker sweeps at
   once), each figure with the load average beside it;
6. **response method**: modal sum against batched direct solve at 6, 18 and 30 coordinates.

Run: ``.venv/bin/python benchmarks/bench_sweep.py [--core] [--quick] [--screen] [--workers]``
(``--core``: items 1–3 only; ``--quick`` skips the 10⁷ run, and with ``--workers`` the 10⁶ one;
``--screen``: item 3's screens only; ``--workers [--against DIR]``: item 5's
:func:`workers_block` only).
"""

from __future__ import annotations

import os
import resource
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


def competent(prob, ids: np.ndarray, responses: bool = True) -> tuple[float, float, np.ndarray]:
    """The competent per-design baseline: wall and CPU seconds per design, T of each design.

    Per design: build the model (``build_study``), assemble, ``scipy.linalg.eigh(C, M)``,
    the static solve, then (``responses``) the 101 speeds as one stacked
    ``numpy.linalg.solve`` and the floor force of all speeds by one vectorised product (no
    Python loop over speeds). Without ``responses`` it is the baseline of the eigen + static
    screen.
    """
    space = design_space(prob)
    speed = prob.operation.speed_range
    omega = 2 * np.pi * np.linspace(speed[0], speed[1], SPEED_POINTS)
    w = omega[:, None, None]
    out_t = []
    start, cpu = time.perf_counter(), time.process_time()
    for flat in ids:
        groups = np.array(np.unravel_index(flat, space.group_sizes))
        study = build_study(prob, types=space.types_of(groups))
        model = study.model
        mats = assemble(model)
        scipy.linalg.eigh(mats.stiffness, mats.mass, eigvals_only=True)
        scipy.linalg.solve(mats.stiffness, model.gravity_load(), assume_a="pos")
        if not responses:
            continue
        z = mats.stiffness + 1j * mats.hysteretic - w**2 * mats.mass + 1j * w * mats.damping
        pk, pb = _force_operators(model)
        worst = 0.0
        for e in study.excitations:
            load = model.point_load(e.body, e.point, e.force).astype(complex)
            x = np.linalg.solve(z, np.broadcast_to(load, z.shape[:-1])[..., None])[..., 0]
            force = x @ pk.T + 1j * omega[:, None] * (x @ pb.T)
            worst = max(worst, float(np.linalg.norm(force, axis=1).max()) / e.amplitude)
        out_t.append(worst)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return wall / len(ids), cpu / len(ids), np.array(out_t)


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


def cli(args: list[str], env: dict | None = None, root: Path = ROOT) -> tuple[float, float, float]:
    """Wall time [s], CPU time [s] and peak RSS [MB] of one CLI run in a fresh process.

    Both times are taken from outside: from spawning the interpreter to its exit (start-up,
    imports and loading or compiling the numba kernel included); the CPU time is the child's
    user + system time (``RUSAGE_CHILDREN``), which the other sessions' load inflates far less
    than the wall time.
    """
    code = (
        "import resource\n"
        "from mountopt.cli import app\n"
        "try:\n"
        f"    app({args!r})\n"
        "except SystemExit as e:\n"
        "    assert not e.code, e.code\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n"
    )
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", code],
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
        env=None if env is None else {**os.environ, **env},
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    rss_kb = done.stdout.strip().splitlines()[-1]
    return wall, cpu, float(rss_kb) / 1024


def screen_rate(evaluator, space, frequencies: bool, repeats: int = 3) -> tuple[float, float]:
    """Designs/s (wall, CPU; best of ``repeats``) of ``screen`` over the whole space."""
    total = space.size
    best, best_cpu = np.inf, np.inf
    for _ in range(repeats):
        start, cpu = time.perf_counter(), time.process_time()
        for first in range(0, total, 10_000):
            ids = np.arange(first, min(first + 10_000, total))
            groups = np.stack(np.unravel_index(ids, space.group_sizes), axis=1)
            evaluator.screen(groups, frequencies=frequencies)
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - cpu)
    return total / best, total / best_cpu


def screens(prob, space, sample: np.ndarray) -> None:
    """The eigen + static screen and the verdict screen against the competent screen."""
    from threadpoolctl import threadpool_limits

    # eigen + static screen alone, against the competent per-design screen
    screen_sample = sample[:200]
    screen_wall, screen_cpu, _ = competent(prob, screen_sample, responses=False)
    evaluator = LayoutEvaluator(space)

    with threadpool_limits(1, user_api="blas"):
        rates = {flag: screen_rate(evaluator, space, flag) for flag in (True, False)}
    (wall_f, cpu_f), (wall_v, cpu_v) = rates[True], rates[False]
    print(
        f"competent per-design screen (build, assemble, eigh, static solve): "
        f"{1 / screen_wall:,.0f} designs/s wall, {1 / screen_cpu:,.0f} designs/s CPU"
    )
    print(
        f"eigen + static screen (BatchEvaluator.screen, every frequency by eigvalsh, chunks "
        f"of 10 000, one BLAS thread): {wall_f:,.0f} designs/s wall, {cpu_f:,.0f} designs/s "
        f"CPU → {screen_wall * wall_f:.0f}× by wall, {screen_cpu * cpu_f:.0f}× by CPU"
    )
    print(
        f"verdict screen (screen(frequencies=False): isolation by inertia, eigvalsh only "
        f"where unproven): {wall_v:,.0f} designs/s wall, {cpu_v:,.0f} designs/s CPU → "
        f"{screen_wall * wall_v:.0f}× the competent screen by wall, "
        f"{screen_cpu * cpu_v:.0f}× by CPU; {cpu_v / cpu_f:.2f}× the eigvalsh screen by CPU"
    )


def _load() -> str:
    """The 1- and 5-minute load averages, for the figure beside which they are printed."""
    one, five, _ = os.getloadavg()
    return f"load {one:.2f}/{five:.2f}"


def _pair(args_a: list[str], args_b: list[str]) -> float:
    """Wall time [s] of two CLI sweeps started together (both finished)."""
    start = time.perf_counter()
    runs = [
        subprocess.Popen(
            [sys.executable, "-m", "mountopt.cli", *a], cwd=ROOT, stdout=subprocess.DEVNULL
        )
        for a in (args_a, args_b)
    ]
    for r in runs:
        if r.wait() != 0:
            raise RuntimeError(f"sweep failed: {r.args}")
    return time.perf_counter() - start


def helper_start_up(repeats: int = 3) -> list[float]:
    """Seconds from starting one helper to its readiness probe's return (imports, the compiled
    kernels, the evaluator: ``executors.HELPER_START_SECONDS``), each in a fresh pool."""
    from concurrent.futures import wait

    from mountopt.sweep.executors import ProcessExecutor
    from mountopt.sweep.table import make_plan

    plan = make_plan(problem())
    out = []
    for _ in range(repeats):
        executor = ProcessExecutor(2)
        start = time.perf_counter()
        executor._start(plan)
        wait(executor._probes)
        out.append(time.perf_counter() - start)
        executor.close()
    return out


def workers_block(tmp: Path, quick: bool, repeats: int = 3, against: Path | None = None) -> None:
    """``--workers 2`` against ``--workers 1``: CLI and in-process, on three sizes.

    Per size the one- and two-worker runs alternate (``repeats`` each, the median reported),
    so both see the same load; the ceiling is what the machine gives two processes at that
    moment: two independent one-worker CLI sweeps at once, ``2 t₁ / t_pair`` (2.0 on two idle
    cores). The output files of both runs are compared byte for byte. With ``against`` (the
    root of another checkout, ``--against DIR``) its ``--workers 2`` is timed in the same
    rounds: the code before a change, on the same load.
    """
    ups = helper_start_up()
    print(
        f"helper start-up (pool start to the readiness probe, fresh pools): "
        f"{', '.join(f'{t:.2f}' for t in ups)} s ({_load()})"
    )
    small = write_toml(tmp, 5, "transmissibility")
    large = write_toml(tmp, 10, "transmissibility")
    sizes = [(small, None), (large, LONG)] + ([] if quick else [(large, 10**6)])
    for path, limit in sizes:
        extra = [] if limit is None else ["--limit", str(limit)]
        designs = limit or 78_125

        def args(name: str, workers: int, path=path, extra=extra) -> list[str]:
            out = ["--out", str(tmp / name), "--quiet", "--workers", str(workers)]
            return ["sweep", str(path), *out, *extra]

        times = {1: [], 2: [], "other": []}
        for _ in range(repeats):
            for w in (1, 2):
                (tmp / f"w{w}.parquet").unlink(missing_ok=True)
                times[w].append(cli(args(f"w{w}.parquet", w))[0])
            if against is not None:
                (tmp / "o.parquet").unlink(missing_ok=True)
                times["other"].append(cli(args("o.parquet", 2), root=against)[0])
        same = (tmp / "w1.parquet").read_bytes() == (tmp / "w2.parquet").read_bytes()
        t1, t2 = float(np.median(times[1])), float(np.median(times[2]))
        print(
            f"workers, CLI, {designs:,} designs: --workers 1 {t1:.2f} s, --workers 2 {t2:.2f} s "
            f"(medians of {repeats}) → {t1 / t2:.2f}× ({_load()}); files byte-identical: {same}"
        )
        if against is not None:
            t_o = float(np.median(times["other"]))
            print(f"  {against}'s --workers 2: {t_o:.2f} s → {t1 / t_o:.2f}× --workers 1 here")
        pair = _pair(args("a.parquet", 1), args("b.parquet", 1))
        print(
            f"  ceiling: two independent --workers 1 sweeps at once {pair:.2f} s → "
            f"{2 * t1 / pair:.2f}× the throughput of one ({_load()})"
        )
        prob = instances.load(instances.single_body(7, 5 if limit is None else 10))
        run_sweep(prob, limit=200, load=False)  # this process warm, as the CLI's is not
        inproc = {}
        for w in (1, 2, 1, 2):
            (tmp / "i.parquet").unlink(missing_ok=True)
            start = time.perf_counter()
            run_sweep(prob, tmp / "i.parquet", workers=w, limit=limit, load=False)
            inproc.setdefault(w, []).append(time.perf_counter() - start)
        i1, i2 = min(inproc[1]), min(inproc[2])
        print(
            f"  in process (warm): --workers 1 {i1:.2f} s, --workers 2 {i2:.2f} s (best of 2) "
            f"→ {i1 / i2:.2f}× ({_load()})"
        )


def main() -> None:
    quick = "--quick" in sys.argv
    from threadpoolctl import threadpool_limits

    # One BLAS thread for the whole run, baselines included, as the CLI and the sweep's
    # chunks use (on these small matrices more threads only contend; benchmarks/README.md).
    threadpool_limits(1, user_api="blas")
    core = "--core" in sys.argv  # only the baselines, the sweeps and the screen rate
    prob = problem()
    space = design_space(prob)
    total = space.size
    print(f"problem: 1 body, 7 free mounts x 5 types = {total:,} designs, 6 coordinates\n")
    if "--workers" in sys.argv:  # the both-cores block alone
        with tempfile.TemporaryDirectory() as tmp:
            flag = sys.argv.index("--against") if "--against" in sys.argv else None
            against = None if flag is None else Path(sys.argv[flag + 1]).resolve()
            workers_block(Path(tmp), quick, against=against)
        return
    if "--screen" in sys.argv:  # the screen block alone
        screens(prob, space, np.linspace(0, total - 1, 500).astype(np.int64))
        return

    sample = np.linspace(0, total - 1, 500).astype(np.int64)
    per_competent, cpu_competent, t_competent = competent(prob, sample)
    competent_total, competent_cpu = per_competent * total, cpu_competent * total
    print(
        f"competent baseline (stacked solve of the 101 speeds): {1e3 * per_competent:.2f} "
        f"ms/design wall, {1e3 * cpu_competent:.2f} ms/design CPU on 500 designs → "
        f"{competent_total:,.0f} s wall, {competent_cpu:,.0f} s CPU for all (extrapolated)"
    )
    per_design, t_naive, f_naive = naive(prob, sample)
    naive_total = per_design * total
    print(
        f"naive loop: {1e3 * per_design:.2f} ms/design ({1 / per_design:,.0f} designs/s) on "
        f"500 designs → {naive_total:,.0f} s for all (extrapolated)"
    )

    def ratios(wall: float, cpu: float) -> str:
        return (
            f"{competent_total / wall:.1f}× the competent baseline by wall time, "
            f"{competent_cpu / cpu:.1f}× by CPU time, {naive_total / wall:.0f}× the naive loop"
        )

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        path = write_toml(tmp, 5, "transmissibility")
        # Cold: a numba cache directory of its own, empty: the first run compiles the kernel.
        cache = {"NUMBA_CACHE_DIR": str(tmp / "numba-cache")}
        out = ["--out", str(tmp / "c0.parquet"), "--quiet"]
        t_cold, cpu_cold, _ = cli(["sweep", str(path), *out], cache)
        print(
            f"sweep (CLI subprocess, --workers 1, COLD: empty numba cache, compiles the "
            f"kernel): {t_cold:.2f} s wall, {cpu_cold:.2f} s CPU → {ratios(t_cold, cpu_cold)}"
        )
        t_cli1, cpu_cli1, rss1 = cli(["sweep", str(path), *out], cache)
        print(
            f"sweep (CLI subprocess, --workers 1, WARM: the same cache, loads the kernel): "
            f"{t_cli1:.2f} s wall, {cpu_cli1:.2f} s CPU incl. interpreter start-up and "
            f"imports → {ratios(t_cli1, cpu_cli1)}; peak RSS {rss1:.0f} MB"
        )
        # The first run after ``make`` (which runs compiled.warm_up after installing): a fresh
        # cache directory, the warm-up in its own process (the install step), then the sweep.
        fresh = {"NUMBA_CACHE_DIR": str(tmp / "numba-installed")}
        warm_code = "from mountopt.batch.compiled import warm_up; warm_up()"
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(
            [sys.executable, "-c", warm_code], cwd=ROOT, check=True, env={**os.environ, **fresh}
        )
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu_warm_up = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        t_first, cpu_first, _ = cli(["sweep", str(path), *out], fresh)
        print(
            f"sweep (CLI subprocess, FIRST RUN AFTER INSTALL: a fresh cache filled by the "
            f"install's warm-up, {cpu_warm_up:.2f} s CPU once): {t_first:.2f} s wall, "
            f"{cpu_first:.2f} s CPU → {ratios(t_first, cpu_first)}"
        )
        floor_path = write_toml(tmp, 5, "floor_force")
        floor_out = ["--out", str(tmp / "f0.parquet"), "--quiet"]
        # the warm-up's cache: it holds the floor-force vectors' kernel too (the cold run's
        # transmissibility sweep compiled only the T kernel)
        t_floor, cpu_floor, _ = cli(["sweep", str(floor_path), *floor_out], fresh)
        print(
            f"sweep (CLI subprocess, WARM, objective floor_force: T and the floor-force "
            f"vectors of every design): {t_floor:.2f} s wall, {cpu_floor:.2f} s CPU = "
            f"{cpu_floor / cpu_cli1:.2f}× the transmissibility sweep's CPU"
        )
        t_start, cpu_start, _ = cli(["--help"])
        print(f"CLI start-up alone (mountopt --help): {t_start:.2f} s wall, {cpu_start:.2f} s CPU")

        run_sweep(prob, limit=200, load=False)  # loads (or compiles) the kernel in-process
        start, cpu = time.perf_counter(), time.process_time()
        run = run_sweep(prob, tmp / "bench.parquet", load=True)
        t_sweep, cpu_sweep = time.perf_counter() - start, time.process_time() - cpu
        table = run.table.to_pandas().set_index("design")
        rows = table.loc[sample]
        diff_t = np.max(np.abs(rows["transmissibility"].to_numpy() - t_naive) / t_naive)
        diff_f = np.max(np.abs(rows["f1_hz"].to_numpy() - f_naive) / f_naive)
        diff_c = np.max(np.abs(rows["transmissibility"].to_numpy() - t_competent) / t_competent)
        print(
            f"sweep (library, in-process, to Parquet): {t_sweep:.2f} s wall, {cpu_sweep:.2f} s "
            f"CPU = {total / t_sweep:,.0f} designs/s → {ratios(t_sweep, cpu_sweep)} (max rel. "
            f"diff. T {max(diff_t, diff_c):.1e}, f1 {diff_f:.1e}; "
            f"{int(table['feasible'].sum()):,} feasible)"
        )
        t_cli2, _, rss2 = cli(
            ["sweep", str(path), "--out", str(tmp / "c2.parquet"), "--quiet", "--workers", "2"]
        )
        print(
            f"sweep (CLI subprocess, --workers 2): {t_cli2:.2f} s → {t_cli1 / t_cli2:.2f}× "
            f"--workers 1; peak RSS of the parent {rss2:.0f} MB"
        )
        if not core:
            t_dask, _, _ = cli(
                [
                    *("sweep", str(path), "--out", str(tmp / "c3.parquet"), "--quiet"),
                    *("--workers", "2", "--scheduler", "local"),
                ]
            )
            print(
                f"sweep (CLI subprocess, Dask LocalCluster, 2 workers): {t_dask:.2f} s → "
                f"{t_cli1 / t_dask:.2f}× --workers 1"
            )

        screens(prob, space, sample)
        cost = problem(objective="cost")
        start = time.perf_counter()
        run_sweep(cost, tmp / "screen.parquet", responses="none", load=False)
        t_screen = time.perf_counter() - start
        print(
            f"screen-only sweep (--responses none, cost objective, table + files): "
            f"{total / t_screen:,.0f} designs/s"
        )
        if core:
            return
        # memory: screen-only sweeps of growing size, same chunk size
        big = write_toml(tmp, 10, "cost")
        sizes = [10**5, 10**6] + ([] if quick else [10**7])
        base = ["sweep", str(big), "--quiet", "--responses", "none"]
        for n in sizes:
            out = tmp / f"m{n}.parquet"
            seconds, _, rss = cli([*base, "--out", str(out), "--limit", str(n)])
            size = out.stat().st_size / 1e6
            print(
                f"memory: {n:>10,} designs screen-only, in-process: {seconds:7.1f} s "
                f"({n / seconds:,.0f} designs/s incl. start-up), peak RSS {rss:.0f} MB, "
                f"file {size:,.0f} MB"
            )
            out.unlink()
        n = sizes[-1]
        out = tmp / "w2.parquet"
        seconds2, _, rss2 = cli([*base, "--out", str(out), "--limit", str(n), "--workers", "2"])
        print(
            f"both cores: {n:,} designs screen-only with --workers 2: {seconds2:.1f} s "
            f"({n / seconds2:,.0f} designs/s) → {seconds / seconds2:.2f}× in-process; "
            f"peak RSS of the parent {rss2:.0f} MB"
        )
        out.unlink()
        # both cores on a longer sweep with every response (start-up amortised)
        full = write_toml(tmp, 10, "transmissibility")
        base = ["sweep", str(full), "--quiet", "--limit", str(LONG)]
        t1, _, _ = cli([*base, "--out", str(tmp / "r1.parquet")])
        t2, _, _ = cli([*base, "--out", str(tmp / "r2.parquet"), "--workers", "2"])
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
