"""Damped modes as DESIGN §5 lists them (issue 14.2) and the undamped-to-damped matching that
gives ``modes[].damping_ratio`` (issue 14.3), each against an independent reference."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import scipy.linalg

from mountopt import analyze
from mountopt.dynamics import (
    damped_modes,
    match_to_damped,
    modal_assurance,
    overdamped_partners,
    undamped_modes,
)
from mountopt.model.loading import load_problem_dict


def _random_system(rng, n, damping_scale):
    a = rng.normal(size=(n, n))
    mass = a @ a.T + n * np.eye(n)
    c = rng.normal(size=(n, n))
    stiffness = c @ c.T + 0.1 * np.eye(n)
    d = rng.normal(size=(n, n))
    damping = damping_scale * (d @ d.T)  # not proportional: truly complex modes
    return mass, damping, stiffness


def _null_shape(mass, damping, stiffness, lam):
    """Displacement shape of a real root from the quadratic pencil λ²M + λB + C directly
    (the smallest right singular vector), not from the state-space eigenvectors."""
    _, _, vh = np.linalg.svd(lam**2 * mass + lam * damping + stiffness)
    return vh[-1].conj()


# -- issue 14.2: real roots -------------------------------------------------------------------


def _sdof_problem(k, b, m):
    data = {
        "name": "sdof",
        "bodies": [{"name": "b", "mass": m, "cog": [0, 0.1, 0], "inertia": np.eye(3).tolist()}],
        "mounts": [
            {
                "name": "M",
                "body": "b",
                "at": [0, 0, 0],
                "stiffness": [k, k, k],
                "damping": [b, b, b],
            }
        ],
        "analysis": {"dofs": ["y"], "band": [0.0, 10.0], "points": 5},
    }
    return load_problem_dict(data)


@pytest.mark.parametrize("zeta", [1.05, 1.5, 3.0, 17.5])
def test_overdamped_single_coordinate_against_the_closed_form(zeta):
    # m ÿ + b ẏ + k y = 0 with b = 2ζ√(km), ζ > 1: λ = −ω(ζ ± √(ζ²−1)), one shape (MAC 1).
    # 1e-9: a 2×2 eigenproblem; for ζ = 17.5 the small root is ω/35, still well conditioned.
    k, m = 4e5, 250.0
    omega = np.sqrt(k / m)
    result = analyze(_sdof_problem(k, 2 * zeta * np.sqrt(k * m), m))
    entries = result.damped_modes
    assert len(entries) == 2 and all(e.overdamped for e in entries)
    roots = omega * (zeta + np.array([-1.0, 1.0]) * np.sqrt(zeta**2 - 1))
    np.testing.assert_allclose(
        [e.natural_frequency_hz for e in entries], roots / (2 * np.pi), rtol=1e-9
    )
    assert [e.damping_ratio for e in entries] == [1.0, 1.0]
    assert [e.damped_frequency_hz for e in entries] == [0.0, 0.0]
    assert (entries[0].partner, entries[1].partner) == (1, 0)
    for e in entries:
        assert e.pair_natural_frequency_hz == pytest.approx(omega / (2 * np.pi), rel=1e-9)
        assert e.pair_damping_ratio == pytest.approx(zeta, rel=1e-9)
    (mode,) = result.modes
    assert mode.damped_mode in (0, 1) and mode.damping_ratio == 1.0


def test_underdamped_single_coordinate_is_one_pair():
    k, m, zeta = 4e5, 250.0, 0.3
    result = analyze(_sdof_problem(k, 2 * zeta * np.sqrt(k * m), m))
    (entry,) = result.damped_modes
    assert not entry.overdamped and entry.partner is None
    assert entry.damping_ratio == pytest.approx(zeta, rel=1e-12)
    assert result.modes[0].damping_ratio == entry.damping_ratio


def test_partners_on_random_heavily_damped_systems():
    # Thousands of random non-proportional systems, damping from light to very heavy. What
    # must hold: every root is in exactly one entry (2·pairs + reals = 2n, exact count);
    # partners name each other; a partner pair's shapes, recomputed from the quadratic
    # pencil by SVD (independent of the state-space eigenvectors), agree to MAC ≥ 0.99;
    # two real roots with MAC < 0.99 are never partners.
    rng = np.random.default_rng(1402)
    unpaired_seen = paired_seen = 0
    for trial in range(2000):
        n = int(rng.integers(1, 5))
        mass, damping, stiffness = _random_system(rng, n, 10.0 ** rng.uniform(-2, 1.5))
        modes = damped_modes(mass, damping, stiffness)
        real = [int(i) for i in modes.overdamped()]
        pairs = modes.oscillating()
        assert 2 * len(pairs) + len(real) == 2 * n, trial
        partners = overdamped_partners(modes, mass)
        assert set(partners) <= set(real)
        for i, j in partners.items():
            assert partners[j] == i and i != j
        lam = modes.eigenvalues.real
        shapes = {i: _null_shape(mass, damping, stiffness, lam[i]) for i in real}
        for i, j in itertools.combinations(real, 2):
            mac = modal_assurance(mass, shapes[i][:, None], shapes[j][:, None])[0, 0]
            if partners.get(i) == j:
                paired_seen += 1
                assert mac >= 0.99 - 1e-6, (trial, mac)
            elif mac < 0.99 - 1e-6:
                unpaired_seen += 1
                assert partners.get(i) != j
    assert paired_seen > 50 and unpaired_seen > 50  # both branches were exercised


# -- issue 14.3: one-to-one matching by shape -------------------------------------------------


def test_matching_equals_brute_force_assignment():
    # Against enumeration of every one-to-one assignment (n ≤ 5: at most 5!·C(q,5) choices),
    # with MAC recomputed here: the matching maximises the summed MAC, uses each damped mode
    # at most once. Ties (equal sums) are compared by value, not by index.
    rng = np.random.default_rng(1403)
    for _ in range(300):
        n = int(rng.integers(1, 5))
        mass, damping, stiffness = _random_system(rng, n, 10.0 ** rng.uniform(-1.5, 1.0))
        und = undamped_modes(mass, stiffness)
        modes = damped_modes(mass, damping, stiffness)
        cols = list(modes.oscillating()) + list(modes.overdamped())
        u = modes.displacement_vectors[:, cols]
        match, mac = match_to_damped(mass, und.shapes, u)
        assert len(set(match)) == n
        phi = und.shapes
        table = np.array(
            [
                [
                    abs(phi[:, r] @ mass @ u[:, c]) ** 2
                    / ((phi[:, r] @ mass @ phi[:, r]) * np.real(u[:, c].conj() @ mass @ u[:, c]))
                    for c in range(u.shape[1])
                ]
                for r in range(n)
            ]
        )
        best = max(
            sum(table[r, p[r]] for r in range(n))
            for p in itertools.permutations(range(u.shape[1]), n)
        )
        assert table[np.arange(n), match].sum() == pytest.approx(best, rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(mac, table[np.arange(n), match], rtol=1e-10, atol=1e-14)


def test_proportional_damping_matches_the_closed_form_ratio():
    # B = αM + βC: the damped shapes are the undamped ones and ζ_r = α/(2ω_r) + βω_r/2.
    # Matched one-to-one by shape, each undamped mode must carry its own ζ_r (1e-9), even
    # where frequencies nearly coincide (two modes 0.1 % apart with very different ζ would
    # defeat a nearest-frequency match once non-proportional terms shift |λ|).
    rng = np.random.default_rng(1404)
    for _ in range(200):
        n = int(rng.integers(2, 7))
        a = rng.normal(size=(n, n))
        mass = a @ a.T + n * np.eye(n)
        omega2 = np.sort(rng.uniform(1.0, 100.0, n))
        omega2[1] = omega2[0] * 1.001
        q = scipy.linalg.qr(rng.normal(size=(n, n)))[0]
        # C = M^½ Q diag(ω²) Qᵀ M^½ has exactly the natural frequencies ω.
        root = scipy.linalg.sqrtm(mass).real
        stiffness = root @ q @ np.diag(omega2) @ q.T @ root
        stiffness = 0.5 * (stiffness + stiffness.T)
        alpha, beta = rng.uniform(0.0, 0.5), rng.uniform(0.0, 0.02)
        damping = alpha * mass + beta * stiffness
        und = undamped_modes(mass, stiffness)
        modes = damped_modes(mass, damping, stiffness)
        cols = list(modes.oscillating()) + list(modes.overdamped())
        match, mac = match_to_damped(mass, und.shapes, modes.displacement_vectors[:, cols])
        zeta_closed = alpha / (2 * und.omega) + beta * und.omega / 2
        if np.any(zeta_closed >= 1.0):
            continue
        np.testing.assert_allclose(modes.damping_ratio[cols][match], zeta_closed, rtol=1e-8)
        np.testing.assert_allclose(mac, 1.0, atol=1e-8)


def _heavily_damped_box(seed):
    rng = np.random.default_rng(seed)
    mounts = []
    for i, (sx, sz) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        k = (np.array([2e5, 5e5, 3e5]) * rng.uniform(0.7, 1.4, 3)).tolist()
        b = (np.array([2e4, 5e4, 3e4]) * rng.uniform(0.05, 3.0, 3)).tolist()
        at = [sx * rng.uniform(0.3, 0.6), 0.0, sz * rng.uniform(0.2, 0.4)]
        mounts.append({"name": f"M{i}", "body": "b", "at": at, "stiffness": k, "damping": b})
    data = {
        "name": "heavy damping",
        "bodies": [
            {
                "name": "b",
                "mass": 400.0,
                "cog": [0.05, 0.3, -0.02],
                "inertia": [[40.0, 2.0, 0.0], [2.0, 60.0, 1.0], [0.0, 1.0, 45.0]],
            }
        ],
        "mounts": mounts,
        "analysis": {"band": [0.5, 30.0], "points": 5},
    }
    return load_problem_dict(data)


@pytest.mark.parametrize("seed", range(6))
def test_damped_modes_entries_against_a_generalised_eigensolve(seed):
    # Independent roots: scipy's QZ on the pencil (λA + D)φ = 0 of eq. (4)-(5), not the
    # standard eigenproblem of −A⁻¹D that the kernel solves. Entries: one per root with
    # Im λ > 0 and one per real root (exact count); frequencies and ζ to 1e-6.
    from mountopt.analysis import build_study
    from mountopt.dynamics import assemble, state_matrices

    problem = _heavily_damped_box(seed)
    result = analyze(problem)
    m = assemble(build_study(problem).model)
    a, d = state_matrices(m.mass, m.damping, m.stiffness)
    lam = scipy.linalg.eigvals(-d, a)
    tol = 1e-7 * np.abs(lam)
    real = lam[np.abs(lam.imag) <= tol].real
    upper = lam[lam.imag > tol]
    assert len(result.damped_modes) == len(real) + len(upper)
    expected = sorted(
        [(abs(x), 1.0, True) for x in real] + [(abs(x), -x.real / abs(x), False) for x in upper],
        key=lambda e: e[0],
    )
    got = [
        (2 * np.pi * e.natural_frequency_hz, e.damping_ratio, e.overdamped)
        for e in result.damped_modes
    ]
    np.testing.assert_allclose([g[0] for g in got], [e[0] for e in expected], rtol=1e-6)
    np.testing.assert_allclose([g[1] for g in got], [e[1] for e in expected], rtol=1e-6)
    assert [g[2] for g in got] == [e[2] for e in expected]
    # modes[] matched one-to-one, each carrying its matched entry's ζ
    matched = [mode.damped_mode for mode in result.modes]
    assert len(set(matched)) == len(matched)
    for mode in result.modes:
        assert mode.damping_ratio == result.damped_modes[mode.damped_mode].damping_ratio
