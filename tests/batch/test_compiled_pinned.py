"""The compiled response kernels return the same floats, bit for bit, as when they were pinned.

:func:`mountopt.batch.compiled.direct_responses` (norms) and :func:`direct_vectors` (complex
vectors) are pinned on seeded random systems: 7 designs of 6 coordinates (one with a zero
pivot at one speed, which the backward-error check must reject), 9 speeds, 2 excitations
(real loads for the norms, complex for the vectors), with and without a design point. The
pinned file was written by the kernels as they were before they were merged into one loop
(``python -m tests.batch.test_compiled_pinned`` rewrites it; only do so for a change meant
to alter the floats). Both kernels run without reassociation (no fastmath), so the floats
depend only on the order of operations, which is what this test holds fixed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mountopt.batch import compiled

pytestmark = pytest.mark.skipif(not compiled.available, reason="numba is not installed")

PINNED = Path(__file__).parent / "data" / "compiled_pinned.npz"


def _systems(seed: int = 20261223):
    rng = np.random.default_rng(seed)
    d, n, n_exc = 7, 6, 2
    a = rng.normal(size=(d, n, n))
    k = a @ a.transpose(0, 2, 1) + n * np.eye(n)
    h = 0.05 * (k + k.transpose(0, 2, 1)) / 2 * rng.uniform(0, 1, (d, 1, 1))
    c = rng.normal(size=(d, n, n))
    b = 0.1 * (c @ c.transpose(0, 2, 1))
    omega = np.linspace(0.5, 6.0, 9)
    # design 6: undamped, diagonal, one mode exactly at a speed: a zero pivot there
    k[6], h[6], b[6] = np.diag(np.arange(1.0, n + 1.0)) * 4.0, 0.0, 0.0
    k[6, 0, 0] = omega[3] ** 2
    pk = rng.normal(size=(d, 3, n)) + 1j * rng.normal(size=(d, 3, n))
    pb = rng.normal(size=(d, 3, n)) + 1j * rng.normal(size=(d, 3, n))
    point = rng.normal(size=(3, n))
    loads = rng.normal(size=(n_exc, n))
    loads_c = loads + 1j * rng.normal(size=(n_exc, n))
    return k, h, b, pk, pb, point, loads, loads_c, omega


def _outputs() -> dict[str, np.ndarray]:
    k, h, b, pk, pb, point, loads, loads_c, omega = _systems()
    out = {}
    for label, p in (("point", point), ("none", None)):
        force, disp, ok = compiled.direct_responses(k, h, b, pk, pb, p, loads, omega)
        out[f"force_{label}"], out[f"ok_{label}"] = force, ok
        total, moved, ok_v = compiled.direct_vectors(k, h, b, pk, pb, p, loads_c, omega)
        out[f"total_{label}"], out[f"ok_vectors_{label}"] = total, ok_v
        if p is not None:
            out["disp_point"], out["moved_point"] = disp, moved
        else:
            assert disp is None and moved is None
    return out


def test_the_compiled_kernels_return_the_pinned_floats_bit_for_bit():
    pinned = np.load(PINNED)
    out = _outputs()
    assert sorted(out) == sorted(pinned.files)
    for name, value in out.items():
        # assert_array_equal: exact equality (nan equals nan), no tolerance
        np.testing.assert_array_equal(value, pinned[name], err_msg=name)
    assert not out["ok_point"][6] and out["ok_point"][:6].all()  # the zero pivot is caught
    assert not out["ok_vectors_point"][6] and out["ok_vectors_point"][:6].all()


if __name__ == "__main__":  # pragma: no cover - regenerates the pinned file
    np.savez_compressed(PINNED, **_outputs())
