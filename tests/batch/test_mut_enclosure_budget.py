"""The tolerance-box proof of the static limits (``batch/enclosure.static_box_proof``): its
sub-box budget and its closed ratings.

- **The tree.** Every examined sub-box is either proven (a leaf) or bisected into two, so a
  proof with p proven sub-boxes examined exactly 2p − 1 (a full binary tree); it holds with a
  budget of 2p − 1 sub-boxes and fails with 2p − 2. A design that is never proven within the
  budget examines exactly :data:`BOX_BUDGET` sub-boxes ("sub-boxes examined at most per
  design") and reports no counterexample.
- **Closed ratings.** A load rating is lo ≤ f ≤ hi and the deflection limit compression ≤
  max (DESIGN §5, as ``optimize/plain_reference.py`` writes them): a sub-box centre whose load
  or compression lies exactly on a limit is no counterexample; one ulp beyond it is.

The machines are the random boxes of ``test_enclosure.py`` (same helper, same seed).
Written for issue 19: mutants that counted each sub-box twice, and that read ``load ≥ hi``
as broken, survived.
"""

from __future__ import annotations

import numpy as np

import mountopt.batch.enclosure as enclosure_module
from mountopt.batch.enclosure import BOX_BUDGET, _enclose, enclosure, static_box_proof

from .test_enclosure import _matrices, _random_design

TOLERANCE = 0.15


def _counted_proof(evaluator, groups, monkeypatch):
    """The proof and the number of sub-boxes it examined (calls of ``_enclose``)."""
    calls = []

    def counting(*args):
        calls.append(1)
        return _enclose(*args)

    monkeypatch.setattr(enclosure_module, "_enclose", counting)
    broken: list = []
    proof = static_box_proof(evaluator, groups, TOLERANCE, broken)
    monkeypatch.setattr(enclosure_module, "_enclose", _enclose)
    return proof, len(calls), broken


def test_a_proof_examines_a_full_binary_tree_and_the_budget_counts_each_sub_box_once(monkeypatch):
    rng = np.random.default_rng(5)
    proven = spent = 0
    for _ in range(12):
        evaluator, groups = _random_design(rng)
        proof, examined, broken = _counted_proof(evaluator, groups, monkeypatch)
        if proof is not None and proof > 1:
            assert examined == 2 * proof - 1
            monkeypatch.setattr(enclosure_module, "BOX_BUDGET", examined)
            assert static_box_proof(evaluator, groups, TOLERANCE) == proof
            monkeypatch.setattr(enclosure_module, "BOX_BUDGET", examined - 1)
            assert static_box_proof(evaluator, groups, TOLERANCE) is None
            monkeypatch.setattr(enclosure_module, "BOX_BUDGET", BOX_BUDGET)
            proven += 1
        elif proof is None and not broken and examined > 1:
            assert examined == BOX_BUDGET  # the whole budget spent, not more, not less
            spent += 1
    assert proven >= 2 and spent >= 2  # both branches exercised (measured: 3 and 3)


def test_a_load_or_compression_exactly_at_its_limit_is_no_counterexample():
    rng = np.random.default_rng(9)
    checked = 0
    for _ in range(6):
        evaluator, groups = _random_design(rng)
        k, c0, mounts, g = _matrices(evaluator, groups)
        gravity = evaluator.layout.gravity
        centre, half = np.ones(len(k)), np.full(len(k), TOLERANCE)
        box = enclosure(c0, mounts, g, k, gravity, centre, half)
        if box is None:
            continue
        load, compression = box["load"], box["compression"]
        args = (c0, mounts, g, k, gravity, centre, half)
        for s in range(len(k)):
            wide = np.column_stack([load - 1.0, load + 1.0])  # every load well inside
            for side, inward in ((1, -np.inf), (0, np.inf)):
                on = wide.copy()
                on[s, side] = load[s]  # the centre's load exactly on the rating's end
                assert _enclose(*args, on, None)[0] != "broken", (s, side)
                beyond = wide.copy()
                beyond[s, side] = np.nextafter(load[s], inward)  # the load one ulp outside
                assert _enclose(*args, beyond, None)[0] == "broken", (s, side)
        limit = compression.max()
        assert _enclose(*args, np.column_stack([load - 1, load + 1]), limit)[0] != "broken"
        below = np.nextafter(limit, -np.inf)
        assert _enclose(*args, np.column_stack([load - 1, load + 1]), below)[0] == "broken"
        checked += 1
    assert checked >= 4
