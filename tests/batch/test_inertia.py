"""The isolation verdict by Sylvester's law of inertia equals the eigenvalues' verdict.

The reference is what the engine did before (and still does with ``frequencies=True``):
``numpy.linalg.eigvalsh`` of each whitened stiffness, f = √max(λ, 0) / 2π, and a design is
isolated when no f lies in the closed window [lo, hi]. A verdict that
:func:`mountopt.batch.inertia.isolation_by_inertia` marks proven must equal it exactly, on
thousands of random matrices: generic spectra over ten decades, free motions (λ = 0),
negative eigenvalues, and eigenvalues placed exactly on, and within 1e-12 of, each edge. The
proof must also not be vacuous: generic designs are proven, and a design with an eigenvalue
closer to an edge than ``eigvalsh``'s own error is never proven.
"""

from __future__ import annotations

import numpy as np
import pytest

from mountopt.batch import BatchEvaluator, inertia
from mountopt.optimize import design_space

from .cases import box, random_designs, shipped

pytestmark = pytest.mark.skipif(not inertia.available, reason="the inertia screen needs numba")

EPS = np.finfo(float).eps


def eigen_verdict(c_hat: np.ndarray, windows: list[tuple[float, float]]) -> np.ndarray:
    """The reference: no frequency from ``eigvalsh`` inside any closed window."""
    freq = np.sqrt(np.clip(np.linalg.eigvalsh(c_hat), 0.0, None)) / (2 * np.pi)
    ok = np.ones(len(c_hat), dtype=bool)
    for lo, hi in windows:
        ok &= ~np.any((freq >= lo) & (freq <= hi), axis=1)
    return ok


def matrices(rng, eigenvalues: np.ndarray) -> np.ndarray:
    """Q diag(λ) Qᵀ with random orthogonal Q (QR of a Gaussian matrix), symmetrised."""
    d, n = eigenvalues.shape
    q, _ = np.linalg.qr(rng.standard_normal((d, n, n)))
    c = (q * eigenvalues[:, None, :]) @ q.transpose(0, 2, 1)
    return 0.5 * (c + c.transpose(0, 2, 1))


def window_edges(rng, d: int) -> list[tuple[float, float]]:
    """One random window [lo, hi] in Hz with lo between 0.5 and 50 Hz, ratio 1.2 to 20."""
    lo = float(rng.uniform(0.5, 50.0))
    return [(lo, lo * float(rng.uniform(1.2, 20.0)))]


@pytest.mark.parametrize("n", [3, 6, 12, 18])
def test_proven_verdicts_equal_eigvalsh_on_generic_spectra(n):
    rng = np.random.default_rng(n)
    proven_share = []
    for _ in range(10):  # 10 windows × 300 matrices per size
        windows = window_edges(rng, 300)
        f = 10 ** rng.uniform(-1, 4, size=(300, n))  # 0.1 Hz … 10 kHz: ten decades of λ
        lam = (2 * np.pi * f) ** 2
        lam[:40, 0] = 0.0  # free motions
        lam[40:60, 0] = -rng.uniform(1e-6, 1.0, 20) * lam[40:60, 1]  # slightly indefinite
        c = matrices(rng, lam)
        ok, proven = inertia.isolation_by_inertia(c, windows)
        expected = eigen_verdict(c, windows)
        assert np.array_equal(ok[proven], expected[proven])
        proven_share.append(proven.mean())
    # Not vacuous. Random orthogonal Q with ten decades of spectrum are the unpivoted
    # factorisation's hard case (pivot growth loosens the gap bound): measured proven shares
    # 0.96 (n = 3) … 0.53 (n = 18); the machines of the engine tests are proven at 99-100 %
    # (test_screen_without_frequencies_gives_the_same_flags).
    assert np.mean(proven_share) > (0.8 if n <= 12 else 0.4)


@pytest.mark.parametrize("offset", [0.0, 1e-15, -1e-15, 1e-13, -1e-13, 1e-12, -1e-12, 1e-9, -1e-9])
def test_eigenvalues_on_and_next_to_the_edges(offset):
    """λ placed at an edge σ (1 + offset): proven verdicts equal eigvalsh's; for |offset|
    below eigvalsh's own error no verdict is proven."""
    rng = np.random.default_rng(abs(hash(offset)) % 2**32)
    n, d = 6, 500
    lo, hi = 8.0, 60.0
    windows = [(lo, hi)]
    f = 10 ** rng.uniform(-0.5, 2.5, size=(d, n))
    edge = np.where(rng.random(d) < 0.5, lo, hi)
    f[:, rng.integers(0, n)] = edge * np.sqrt(1 + offset)
    c = matrices(rng, (2 * np.pi * f) ** 2)
    ok, proven = inertia.isolation_by_inertia(c, windows)
    expected = eigen_verdict(c, windows)
    assert np.array_equal(ok[proven], expected[proven])
    # An eigenvalue within eigvalsh's error allowance 64 n ε ‖Ĉ‖_F of σ can fall on either side
    # in the reference: such a design must never be proven. Half the allowance is taken, so
    # that the rounding of Q diag(λ) Qᵀ (a few ε ‖Ĉ‖) cannot move a placed eigenvalue out.
    sigma = (2 * np.pi * edge) ** 2
    allowance = 32 * n * EPS * np.linalg.norm(c, axis=(1, 2))
    near = np.abs(offset) * sigma + 8 * EPS * sigma < allowance
    assert not np.any(proven & near)
    if abs(offset) >= 1e-9:
        assert proven.mean() > 0.5  # far enough from the edge to be decided


def test_counts_equal_the_number_of_eigenvalues_below_each_shift():
    rng = np.random.default_rng(7)
    n, d = 6, 2000
    lam = (2 * np.pi * 10 ** rng.uniform(0, 2.5, size=(d, n))) ** 2
    c = matrices(rng, lam)
    sigmas = (2 * np.pi * np.array([3.0, 10.0, 30.0, 100.0])) ** 2
    count, proven = inertia.negative_pivots(c, sigmas)
    reference = (np.linalg.eigvalsh(c)[:, :, None] < sigmas[None, None, :]).sum(axis=1)
    assert np.array_equal(count[proven], reference[proven])
    assert proven.mean() > 0.9


def test_nan_and_empty_batches_are_undecided_or_empty():
    c = np.full((2, 6, 6), np.nan)
    ok, proven = inertia.isolation_by_inertia(c, [(5.0, 50.0)])
    assert not proven.any()
    ok, proven = inertia.isolation_by_inertia(np.zeros((0, 6, 6)), [(5.0, 50.0)])
    assert ok.shape == proven.shape == (0,)


@pytest.mark.parametrize(
    "make",
    [
        lambda: box("linear"),
        lambda: box("tables"),
        lambda: shipped("compressor-skid.toml"),
        lambda: shipped("lathe-select.toml"),
    ],
    ids=["box", "box tables", "compressor skid", "lathe-select"],
)
def test_screen_without_frequencies_gives_the_same_flags(make):
    problem = make()
    evaluator = BatchEvaluator(design_space(problem))
    groups = random_designs(problem, 40, seed=3)
    full = evaluator.screen(groups)
    fast = evaluator.screen(groups, frequencies=False)
    assert fast.frequency_hz is None and fast.isolation_ratio is None
    for name in ("isolation_ok", "load_ok", "deflection_ok", "tilt_ok", "feasible"):
        assert np.array_equal(getattr(fast, name), getattr(full, name)), name
    np.testing.assert_array_equal(fast.load, full.load)
    # Real machines are decided by inertia (measured 99-100 % on 300 designs each), so the
    # fast path is not the eigen-solve in disguise.
    choice = evaluator.space.mount_indices(groups)
    plain = ~evaluator.candidates.has_table(choice).any(axis=1)
    c_hat = evaluator.layout.stiffness(full.stiffness[plain])
    if c_hat.size:
        _, proven = inertia.isolation_by_inertia(c_hat, evaluator.isolation_windows)
        assert proven.mean() > 0.9
