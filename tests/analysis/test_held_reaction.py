"""Coordinates held at zero that carry a static reaction are named (the 3-DOF lathe).

``lathe-3dof`` keeps y, rx, rz of each of its five bodies. Its bodies stand at different
heights on 10⁹ N/m joints, so a pitch (rz) of the machine needs x motions of the bodies,
which are held at zero: the pitch is locked, the weight's moment about z goes into the
constraint, and the four mounts carry 12316 / 12306 N where the 6-DOF lathe's carry
14900 / 9723 N. The reaction is checked against an independent solve: the full 6N-coordinate
stiffness with the held coordinates as Lagrange constraints, [[K, Bᵀ], [B, 0]] [δ; λ] = [F; 0],
whose multipliers λ are the constraint's generalised forces (linear mounts of the ES 3x50's
stiffness, so the solve is one linear system; 1e-6 relative: two solves of the same system
with joints 10⁴ times stiffer than the mounts, condition number ~1e10).
"""

from __future__ import annotations

import numpy as np
import pytest

import mountopt
from mountopt.analysis import build_study
from mountopt.analysis.statics import static_summary
from mountopt.analysis.support import held_reaction, model_warnings
from mountopt.dynamics import Model, assemble

from .test_advice_moves import ROOT, _box

LATHE_3DOF = ROOT / "problems" / "lathe-3dof.toml"
LATHE = ROOT / "problems" / "lathe.toml"


def _linear_lathe():
    """The 3-DOF lathe on linear mounts of the ES 3x50's stiffness (no curve)."""
    problem = mountopt.load_problem(LATHE_3DOF)
    data = problem.to_dict()
    es = problem.mount_properties(problem.mounts[0])
    for mount in data["mounts"]:
        mount.pop("type", None)
        mount["stiffness"] = list(es.stiffness)
    return mountopt.Problem.from_dict(data)


def _lagrange_reaction(study):
    """(force, moment about the CoG) of the held coordinates' multipliers, by KKT."""
    model = study.model
    full = Model(model.bodies, model.elements, vertical=model.vertical, gravity=model.gravity)
    k = assemble(full).stiffness
    n = k.shape[0]
    held = np.setdiff1d(np.arange(n), model.kept)
    b = np.zeros((held.size, n))
    b[np.arange(held.size), held] = 1.0
    kkt = np.block([[k, b.T], [b, np.zeros((held.size, held.size))]])
    rhs = np.concatenate([full.gravity_load(), np.zeros(held.size)])
    solution = np.linalg.solve(kkt, rhs)
    generalised = np.zeros(n)
    generalised[held] = -solution[n:]  # K δ + Bᵀλ = F: the constraint exerts −Bᵀλ
    per_body = generalised.reshape(-1, 6)
    mass = np.array([b.mass for b in model.bodies])
    cogs = np.array([b.cog for b in model.bodies])
    centre = (mass[:, None] * cogs).sum(0) / mass.sum()
    moment = (per_body[:, 3:] + np.cross(cogs - centre, per_body[:, :3])).sum(0)
    return per_body[:, :3].sum(0), moment


def test_the_reaction_equals_the_lagrange_multipliers_of_the_held_coordinates():
    study = build_study(_linear_lathe())
    reaction = held_reaction(study, static_summary(study))
    assert reaction is not None and reaction.coordinates == ("x",)
    force, moment = _lagrange_reaction(study)
    scale = reaction.weight_n * 0.95  # the weight times the mounts' half-spacing
    np.testing.assert_allclose(reaction.moment_nm, moment, rtol=1e-6, atol=1e-9 * scale)
    np.testing.assert_allclose(reaction.force_n, force, rtol=1e-6, atol=1e-9 * reaction.weight_n)
    assert abs(reaction.moment_nm[2]) > 0.1 * scale  # the pitch moment: a large share


def test_the_shipped_3dof_lathe_warns_and_the_moment_is_what_the_6dof_mounts_carry():
    """The 3-DOF lathe's constraint takes 9814 N m about z. The 6-DOF lathe carries the
    weight's moment by unequal loads, 2 × (14900 − 9723) N × 0.95 m = 9837 N m about its
    CoG: the same moment to 1 % (the 6-DOF machine also translates and tilts a little, which
    moves its CoG's lever)."""
    result = mountopt.analyze(mountopt.load_problem(LATHE_3DOF))
    (line,) = [w for w in result.warnings if w.startswith("held coordinates")]
    assert "with x held at zero (analysis.dofs)" in line and "N m about the centre" in line
    assert line in model_warnings(mountopt.load_problem(LATHE_3DOF))  # solve, sweep print it
    study = result.study
    reaction = held_reaction(study, static_summary(study))
    six = mountopt.analyze(mountopt.load_problem(LATHE))
    loads = {m.name: m.static_load_n for m in six.mounts}
    carried = (loads["M1"] + loads["M4"] - loads["M2"] - loads["M3"]) * 0.95
    assert abs(reaction.moment_nm[2]) == pytest.approx(carried, rel=0.01)
    assert not [w for w in six.warnings if w.startswith("held coordinates")]


def test_no_reaction_when_nothing_couples_into_the_held_coordinates():
    """A box with its CoG at the mounts' height, centred: tilting under gravity moves no
    mount point horizontally, so holding x, z, ry takes nothing; with the CoG raised and off
    centre it tilts, the mount points move sideways and the held x and z carry that."""
    for cog, expected in [((0.0, 0.0, 0.0), False), ((0.12, 0.45, 0.03), True)]:
        problem = _box((20.0, 40.0), cog=cog)
        data = problem.to_dict()
        data["analysis"]["dofs"] = ["y", "rx", "rz"]
        study = build_study(mountopt.Problem.from_dict(data))
        assert (held_reaction(study, static_summary(study)) is not None) is expected
