"""The node bound's remainder term decides: instances where the first-order term alone is
above the best completion's true value (:mod:`mountopt.optimize.nodebound`).

Above every mode the floor force is f = f₁ + r (module docstring of ``nodebound``). In modal
form, with K̂φ_i = λ_iφ_i and c_i = Qφ_i(φ_iᵀF̂) (undamped),

    f = −Σ_i λ_i/(Ω² − λ_i) c_i,        f₁ = −Σ_i λ_i/Ω² c_i:

each mode's term is amplified by Ω²/(Ω² − λ_i) > 1, but by more for the stiffer modes. For
one degree of freedom (or modes whose c_i point the same way) |f| > |f₁|, which is why the
instances of ``test_nodebound.py`` never needed the remainder. When a stiff mode's term
opposes the soft ones', the sum shrinks and |f| < |f₁|: then a bound without the remainder
exceeds the truth. A seeded search over inclined, strongly anisotropic mounts under a force
far from the centre of gravity, with the band starting just above the stiffest completion's
top mode, found such nodes (lead alone up to 1.8× the best completion's T); the seeds below
are kept. What is proven:

- on those machines the first-order term alone (the bound with ‖r‖'s bound set to 0) exceeds
  the smallest T of some node's completions, so these tests fail if the remainder is dropped;
- the bound with the remainder stays ≤ min T over the completions on every node at every
  depth (every prefix enumerated; each completion's T by the engine on all 101 speeds);
- the same on 40 further machines of the generator (soundness on every node, > 1,000).

What these tests do not catch: a remainder weakened rather than dropped. With ‖r‖'s bound
scaled by 0.8, 0.5, 0.2 or 0.1 no node of 600 machines of this generator breaks (dropping it
breaks 46 node depths there): the norm bound ‖Q‖‖W‖²‖F̂‖/(Ω²σ) is at least 10× loose on
them, so no instance of this kind can tell those variants from the proof.
"""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest

from mountopt.model import Catalog
from mountopt.model.loading import load_problem_dict
from mountopt.model.machines import box_machine
from mountopt.optimize import design_space
from mountopt.optimize.discrete import SearchOptions, TypeSearch
from mountopt.optimize.evaluate import LayoutEvaluator

#: Machines of :func:`_coupled_machine` where the remainder decides (found among seeds 0–139).
DECISIVE_SEEDS = (66, 80, 104, 123)
#: The engine's T against itself in other batch shapes: 1e-12 relative (as test_nodebound).
RTOL = 1e-12


def _axes(rng, degrees: float) -> list[list[float]]:
    """A mount's local axes: turned by up to ``degrees`` about z, then about x."""
    a, b = np.radians(rng.uniform(-degrees, degrees, 2))
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rx = np.array([[1, 0, 0], [0, np.cos(b), -np.sin(b)], [0, np.sin(b), np.cos(b)]])
    return (rz @ rx).tolist()


def _data(seed: int, band: tuple[float, float]):
    """(problem, generator) of one box on four mounts with 2–4 anisotropic types."""
    rng = np.random.default_rng(seed)
    entries = []
    for t in range(int(rng.integers(2, 5))):
        f = float(np.exp(rng.uniform(np.log(0.2), np.log(10.0))))
        k_y = 2.0e5 * f
        ratios = np.exp(rng.uniform(np.log(0.05), np.log(3.0), 2))  # x and z against y
        b = [float(rng.uniform(0, 1)) * 300 * f**0.5 for _ in range(3)]
        entries.append(
            {
                "name": f"t{t}",
                "stiffness": [k_y * float(ratios[0]), k_y, k_y * float(ratios[1])],
                "damping": b,
                "load_range": [0.0, 1e9],
                "source": "test",
            }
        )
    cat = Catalog.from_data([("t.toml", {"family": "T", "types": entries})])
    size = rng.uniform(0.2, 2.5, 3)
    mass = float(rng.uniform(100, 2000))
    hx, hz = rng.uniform(0.2, 1.2, 2)
    points = {
        "M1": [hx, 0.0, hz],
        "M2": [hx, 0.0, -hz],
        "M3": [-hx, 0.0, hz],
        "M4": [-hx, 0.0, -hz],
    }
    cog = [float(rng.uniform(-0.5, 0.5)) * hx, float(rng.uniform(0.1, 1.0))]
    cog.append(float(rng.uniform(-0.5, 0.5)) * hz)
    at = (np.array(cog) + rng.uniform(-1.5, 1.5, 3)).tolist()  # far from the CoG
    data = box_machine(
        "b",
        mass,
        cog,
        points,
        size=tuple(size),
        types=[e["name"] for e in entries],
        force={"at": at, "direction": rng.normal(size=3).tolist(), "amplitude": 100.0},
        speed_range=band,
        design={"isolation_ratio": 1.01, "objective": "transmissibility"},
    )
    inclination = float(rng.choice([0.0, 30.0, 60.0]))
    for mount in data["mounts"]:
        if inclination:
            mount["axes"] = _axes(rng, inclination)
    return load_problem_dict(data, catalog=cat), rng


def _coupled_machine(seed: int) -> LayoutEvaluator:
    """The machine of ``seed`` with its band from 1.01–2× the stiffest completion's top mode
    (where the bound applies) to 1.02–2× higher."""
    problem, rng = _data(seed, (50.0, 60.0))
    search = TypeSearch(LayoutEvaluator(design_space(problem)), SearchOptions("transmissibility"))
    _, hi = search._ranges(np.zeros((1, 0), dtype=np.int64), search.k_lo, search.k_hi)
    lam = np.linalg.eigvalsh(search.evaluator._stiffness(hi, whitened=True))[0, -1]
    low = np.sqrt(lam) / (2 * np.pi) * float(rng.uniform(1.01, 2.0))
    problem, _ = _data(seed, (low, low * float(rng.uniform(1.02, 2.0))))
    return LayoutEvaluator(design_space(problem))


def _every_node(evaluator: LayoutEvaluator):
    """(bound, first-order term alone, min T over the completions) of every prefix of every
    depth below the leaves, (N,) each."""
    search = TypeSearch(evaluator, SearchOptions("transmissibility"))
    assert search.force.active
    lead_only = copy.copy(search.force)
    lead_only.q_norm = 0.0  # ‖r‖ ≤ ‖Q‖‖W‖²‖F̂‖/(Ω²σ) becomes 0: the remainder dropped
    sizes = [int(n) for n in search.sizes]
    everything = np.array(list(itertools.product(*map(range, sizes))), dtype=np.int64)
    force, _ = evaluator.responses(everything)
    out = []
    for depth in range(1, len(sizes)):
        prefixes = np.array(list(itertools.product(*map(range, sizes[:depth]))), dtype=np.int64)
        lo, hi = search._ranges(prefixes, search.k_lo, search.k_hi)
        b_lo, b_hi = search._ranges(prefixes, search.b, search.b)
        lam = np.linalg.eigvalsh(evaluator._stiffness(hi, whitened=True))[:, -1]
        # ``everything`` is lexicographic: the completions of prefix p are one block
        truth = force.reshape(len(prefixes), -1).min(axis=1)
        out.append(
            (
                search.force.lower_bound(lo, hi, b_lo, b_hi, lam),
                lead_only.lower_bound(lo, hi, b_lo, b_hi, lam),
                truth,
            )
        )
    return (np.concatenate(column) for column in zip(*out, strict=True))


@pytest.mark.parametrize("seed", DECISIVE_SEEDS)
def test_bound_holds_where_the_first_order_term_alone_exceeds_the_best_completion(seed):
    bound, lead, truth = _every_node(_coupled_machine(seed))
    # The remainder decides here: without it the bound is above the truth on some node ...
    assert np.any(lead > truth * (1 + RTOL)), (seed, (lead / truth).max())
    # ... and with it the bound holds on every node.
    assert np.all(bound <= truth * (1 + RTOL)), (seed, (bound / truth).max())


def test_bound_is_not_vacuous_on_every_machine_where_the_remainder_decides():
    # Where the remainder decides the band starts close to the modes (σ ≪ Ω²) and the bound
    # is weak; it is still positive on some nodes of some of these machines.
    assert (
        sum(int(np.sum(next(iter(_every_node(_coupled_machine(s)))) > 0)) for s in DECISIVE_SEEDS)
        > 0
    )


def test_bound_holds_on_every_node_of_further_coupled_machines():
    nodes = 0
    for seed in range(200, 240):
        bound, _, truth = _every_node(_coupled_machine(seed))
        assert np.all(bound <= truth * (1 + RTOL)), (seed, (bound / truth).max())
        nodes += len(bound)
    assert nodes > 1000
