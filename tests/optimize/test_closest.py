"""The explanation of ``infeasible`` reads every isolation window (several operating ranges).

With several operating ranges (or orders) the evaluator has no single speed range; before,
the closest-infeasible bookkeeping (:mod:`mountopt.optimize.closest`) then read no window at
all: the "nearest" design within its ratings was the first one seen, the diagnosis had no
isolation reach, and the load-range relaxation was read off designs that fail isolation
("widen that load rating by 0 N"). What is proven here:

- :func:`isolation_reach` over several bands is the largest ratio the kernel's isolation rule
  (:func:`mountopt.dynamics.isolation.isolation_over_ranges`) accepts, on thousands of random
  designs; :func:`window_depth` is 0 for every isolated design and positive for every mode
  strictly inside a window;
- on random multi-range boxes that no design makes feasible, the explanation (constraint,
  shortfall, relaxations, the designs named in the message) equals a brute force over every
  design, each analysed one at a time by the kernel (``build_study``, ``static_summary``,
  ``scipy.linalg.eigh``);
- the CLI prints the same explanation, and ``solve --json`` carries it (DESIGN §8).
"""

from __future__ import annotations

import itertools
import json
import re

import numpy as np
import pytest
import scipy.linalg
from typer.testing import CliRunner

from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.cli import app
from mountopt.dynamics import assemble
from mountopt.dynamics.isolation import ForcingRange, isolation_over_ranges
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine, corner_points
from mountopt.optimize import design_space, solve
from mountopt.optimize.closest import isolation_reach, window_depth

from .small_problems import catalog, random_ranges
from .test_parallel import _random_types

RATIO = 1.15
#: Frequencies of the batched engine against scipy's eigh per design: ~1e-13 relative; the
#: reach is a ratio of them, so 1e-9 leaves a wide margin and still tells designs apart.
REACH_RTOL = 1e-9
#: Static loads of the engine's batched solve against the kernel's: ~1e-10 relative (the
#: same tolerance as ``test_diagnose``).
LOAD_RTOL = 1e-6


# -- the two measures, against the kernel's isolation rule ---------------------------------------
def _random_bands(rng) -> list[ForcingRange]:
    bands = []
    for r in range(int(rng.integers(1, 4))):
        lo = float(rng.uniform(5.0, 40.0))
        order = float(rng.choice([0.5, 1.0, 2.0]))
        bands.append(ForcingRange(f"r{r}", order, (lo, lo * float(rng.uniform(1.05, 1.5)))))
    return bands


def _near_edges(rng, bands, n: int) -> np.ndarray:
    """n natural frequencies, most of them near some band's edges (where the rule decides)."""
    edges = np.array([b.frequency_range_hz for b in bands]).ravel()
    return rng.choice(edges, n) * rng.uniform(0.6, 1.6, n)


def test_isolation_reach_is_the_largest_ratio_the_kernel_rule_accepts_over_every_band():
    rng = np.random.default_rng(13)
    checked = 0
    for _ in range(3000):
        bands = _random_bands(rng)
        freq = _near_edges(rng, bands, 6)
        reach = float(isolation_reach(freq[None], [b.frequency_range_hz for b in bands])[0])
        # Just below the reach every window is clear, just above some mode is inside one.
        below = isolation_over_ranges(freq, tuple(bands), reach * (1 - 1e-9))
        above = isolation_over_ranges(freq, tuple(bands), reach * (1 + 1e-9))
        assert all(v.ok for v in below), (freq, bands, reach)
        assert not all(v.ok for v in above), (freq, bands, reach)
        checked += len(bands) > 1
    assert checked > 1000  # several bands on most draws
    # one band may be given as a plain (lo, hi) pair, as before
    freq = np.array([[3.0, 9.0, 40.0]])
    assert isolation_reach(freq, (10.0, 20.0))[0] == pytest.approx(10.0 / 9.0, rel=1e-15)


def test_window_depth_is_zero_for_isolated_designs_and_positive_strictly_inside_a_window():
    rng = np.random.default_rng(14)
    for _ in range(3000):
        bands = _random_bands(rng)
        freq = _near_edges(rng, bands, 6)
        verdicts = isolation_over_ranges(freq, tuple(bands), RATIO)
        windows = np.array([v.window_hz for v in verdicts])
        depth = float(window_depth(freq[None], windows)[0])
        strictly = any(((freq > lo) & (freq < hi)).any() for lo, hi in windows)
        assert depth >= 0.0
        if all(v.ok for v in verdicts):
            assert depth == 0.0
        assert (depth > 0.0) == strictly, (freq, windows, depth)


# -- random infeasible multi-range boxes against a brute force -----------------------------------
def _machine_data(seed: int) -> tuple[dict, dict]:
    """(problem data, types) of a 4-mount box with 4 random types (256 designs) and 2–3
    operating ranges at random orders."""
    rng = np.random.default_rng(seed)
    types = _random_types(rng, 4)
    ranges = random_ranges(rng)
    data = box_machine(
        "box",
        600.0,
        [float(rng.uniform(-0.15, 0.15)), 0.45, 0.03],
        corner_points(0.6, 0.4),
        size=(1.4, 0.7, 0.9),
        types=tuple(types),
        force={"at": [0.3, 0.7, 0.1], "direction": [0.2, 1.0, 0.1]},
        speed_range=(10.0, 20.0),
        design={"isolation_ratio": RATIO, "objective": "transmissibility"},
    )
    data["operation"] = ranges
    return data, types


def _machine(seed: int):
    data, types = _machine_data(seed)
    return load_problem_dict(data, catalog=catalog(types))


def _brute_force(problem) -> list[dict]:
    """Every design analysed on its own by the kernel: names, frequencies, flags, measures."""
    space = design_space(problem)
    rows = []
    for choice in itertools.product(*(range(n) for n in space.group_sizes)):
        types = space.types_of(np.array(choice))
        study = build_study(problem, types=types)
        summary = static_summary(study)
        matrices = assemble(summary.model)
        lam = scipy.linalg.eigh(matrices.stiffness, matrices.mass, eigvals_only=True)
        freq = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
        verdicts = isolation_over_ranges(freq, study.forcing_ranges, RATIO)
        short = max(
            max(t.load_range[0] - load, load - t.load_range[1], 0.0)
            for t, load in zip(types.values(), summary.load, strict=True)
        )
        bands = [f.frequency_range_hz for f in study.forcing_ranges]
        rows.append(
            {
                "names": ", ".join(f"{m}: {t.name}" for m, t in types.items()),
                "short names": ", ".join(t.name for t in types.values()),
                "frequency_hz": freq,
                "windows": [v.window_hz for v in verdicts],
                "isolated": all(v.ok for v in verdicts),
                "rated": short == 0.0,
                "short": short,
                "reach": float(isolation_reach(freq[None], bands)[0]),
                "depth": float(window_depth(freq[None], [v.window_hz for v in verdicts])[0]),
            }
        )
    return rows


def _window_text(row: dict) -> str:
    """The message's description of a design's modes in the windows (as ``diagnose.py``)."""
    parts = []
    for lo, hi in row["windows"]:
        inside = [f for f in row["frequency_hz"] if lo <= f <= hi]
        if inside:
            parts.append(
                ", ".join(f"{f:.2f}" for f in inside) + f" Hz inside [{lo:.2f}, {hi:.2f}] Hz"
            )
    return "; ".join(parts)


def _best(rows: list[dict], key: str, larger: bool) -> tuple[float, list[dict]]:
    """The best value of ``key`` over ``rows`` and every row within tolerance of it (ties:
    duplicate types give identical designs)."""
    values = np.array([r[key] for r in rows])
    best = float(values.max() if larger else values.min())
    tol = REACH_RTOL * max(abs(best), 1.0)
    return best, [r for r in rows if abs(r[key] - best) <= tol]


def _reach_relax(reach: float) -> str:
    if reach > 1:
        return f"accept isolation_ratio below {reach:.4g}"
    return "no isolation ratio above 1 is reachable together with the other limits"


# Seeds (of :func:`_machine_data`) where no design is feasible, found by solving seeds 0–159:
# 4, 5, 7 and 16 isolate no design (5: no ratio above 1 is reachable); 17, 44 and 52 isolate
# some and rate others, never both.
ISOLATION_SEEDS = (4, 5, 7, 16)
BOTH_SEEDS = (17, 44, 52)


@pytest.mark.parametrize("seed", ISOLATION_SEEDS)
def test_isolation_blocker_names_the_best_reach_over_every_window_as_brute_force(seed):
    problem = _machine(seed)
    assert len(problem.operation) >= 2
    rows = _brute_force(problem)
    assert not any(r["isolated"] for r in rows)
    rated = [r for r in rows if r["rated"]]
    assert rated  # the reach is read among the designs meeting the load ratings
    result = solve(problem)
    assert result.status == "infeasible"
    inf = result.infeasibility
    assert inf.constraint == "isolation"
    reach, reaching = _best(rated, "reach", larger=True)
    # shortfall = required − reach; reach to REACH_RTOL (see above)
    assert inf.shortfall == pytest.approx(RATIO - reach, abs=REACH_RTOL * 10)
    assert _reach_relax(reach) in inf.relax, inf.relax
    assert any(f"({r['names']}) reaches a ratio of {reach:.4g}" in inf.message for r in reaching)
    # the nearest design within its ratings: least depth in every window
    _, nearest = _best(rated, "depth", larger=False)
    assert any(f"the nearest design has {_window_text(r)};" in inf.message for r in nearest), (
        inf.message
    )


@pytest.mark.parametrize("seed", BOTH_SEEDS)
def test_isolation_and_load_range_blocker_equals_brute_force_over_every_window(seed):
    problem = _machine(seed)
    rows = _brute_force(problem)
    isolated = [r for r in rows if r["isolated"]]
    rated = [r for r in rows if r["rated"]]
    assert isolated and rated and not any(r["isolated"] and r["rated"] for r in rows)
    result = solve(problem)
    assert result.status == "infeasible"
    inf = result.infeasibility
    assert inf.constraint == "isolation and load range"
    # The isolated design nearest its ratings, and by how much (the shortfall) ...
    short, nearest_isolated = _best(isolated, "short", larger=False)
    assert inf.shortfall == pytest.approx(short, rel=LOAD_RTOL)
    assert any(f"(nearest: {r['short names']};" in inf.message for r in nearest_isolated)
    assert f"by {short:.0f} N" in inf.message
    # ... the rated design nearest isolation, by its depth in every window ...
    _, nearest_rated = _best(rated, "depth", larger=False)
    assert any(
        f"(nearest: {r['short names']}; {_window_text(r)})" in inf.message for r in nearest_rated
    ), inf.message
    # ... and each constraint's exact relaxation with the other one met: the best reach over
    # every window among rated designs, the least overload among isolated ones (never 0 N).
    reach, _ = _best(rated, "reach", larger=True)
    assert _reach_relax(reach) in inf.relax, inf.relax
    assert short > 0.5
    assert f"widen that load rating by {short:.0f} N (or offer types rated for it)" in inf.relax


# -- the CLI -------------------------------------------------------------------------------------
def _toml_value(value) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(float(value)) if isinstance(value, float) else repr(value)


def _write(tmp_path, seed: int):
    """The problem and its catalogue as TOML files (inline tables); the problem's path."""
    data, types = _machine_data(seed)
    entries = [
        {"name": n, "stiffness": k, "damping": b, "load_range": r, "price": p, "source": "test"}
        for n, (k, b, r, p) in types.items()
    ]
    (tmp_path / "cat.toml").write_text(f'family = "T"\ntypes = {_toml_value(entries)}\n')
    data["catalogs"] = ["cat.toml"]
    path = tmp_path / "multi.toml"
    path.write_text("".join(f"{k} = {_toml_value(v)}\n" for k, v in data.items()))
    return path


def test_cli_explains_a_multi_range_infeasible_problem_as_the_library(tmp_path):
    path = _write(tmp_path, BOTH_SEEDS[0])
    library = solve(_machine(BOTH_SEEDS[0])).infeasibility
    runner = CliRunner()
    done = runner.invoke(app, ["solve", str(path), "--json", "-q"])
    assert done.exit_code == 0, done.output
    document = json.loads(done.stdout)
    assert document["status"] == "infeasible"
    inf = document["infeasibility"]
    assert inf["constraint"] == library.constraint == "isolation and load range"
    assert inf["message"] == library.message
    assert inf["shortfall"] == pytest.approx(library.shortfall, rel=1e-12)
    assert tuple(inf["relax"]) == library.relax
    assert any(r.startswith("accept isolation_ratio below") for r in inf["relax"])
    text = runner.invoke(app, ["solve", str(path)])
    assert text.exit_code == 0
    plain = re.sub(r"\s+", " ", text.output)
    assert "isolation and the load ratings cannot be met together" in plain
    assert re.search(r"accept isolation_ratio below \d", plain), plain
