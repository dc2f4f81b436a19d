"""The shipped ES catalogues: the paper's numbers, the family, and the derived curve and range.

Every derived number of ``catalogs/es.toml`` is recomputed here from the derivation its
``source`` states, so a changed number or a changed derivation shows up as a failure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from mountopt.model import ResolvedMountType, load_catalogs, load_problem

ROOT = Path(__file__).resolve().parents[2]
CATALOGS = ROOT / "catalogs"
ES = CATALOGS / "es.toml"
LATHE = ROOT / "problems" / "lathe.toml"

G = 9.80665  # m/s^2
LATHE_MASS = 5021.64  # kg, SUPPORT paper section 3.1
ELEMENTS = 12  # four ES 3x50, three ES 1x50 each
F_REF = LATHE_MASS * G / ELEMENTS  # N, reference load per ES 1x50
K_DYN = 5e5  # N/m, the paper's c_y of ES 3x50 divided by 3
DYNAMIC_RATIO = 1.3  # assumed, see the source of ES 1x50
STRAINS = (0.0, 0.025, 0.05, 0.075, 0.10, 0.125, 0.15, 0.175, 0.20, 0.25)


def es1() -> ResolvedMountType:
    return load_catalogs([ES]).lookup("ES 1x50")


def curve_of(t: ResolvedMountType) -> PchipInterpolator:
    """The curve as the analysis joins its points (PCHIP, mountopt.dynamics.nonlinear)."""
    assert t.force_deflection is not None
    d, f = np.array(t.force_deflection).T
    return PchipInterpolator(d, f)


def slope_at_load(t: ResolvedMountType, load: float) -> float:
    """Tangent dF/dd of the curve where it carries `load` [N/m]."""
    spline = curve_of(t)
    d = spline.solve(load, extrapolate=False)
    (d,) = d[(d >= 0.0) & (d <= t.force_deflection[-1][0])]
    return float(spline.derivative()(d))


def test_every_shipped_catalogue_loads_together() -> None:
    files = sorted(CATALOGS.glob("*.toml"))
    assert {p.name for p in files} >= {"es.toml", "es-hardness.toml"}
    catalog = load_catalogs(files)
    es = [t for t in catalog if t.family == "ES"]
    assert len(es) == 10
    assert {t.family for t in catalog} <= {"ES", "EM"}  # EM: the genset example's mounts
    for t in catalog:
        assert t.source.strip()
        assert t.price is None  # no source gives prices


def test_es_family_names() -> None:
    assert load_catalogs([ES]).names() == ("ES 1x50", "ES 2x50", "ES 3x50", "ES 4x50")


def test_es_3x50_is_the_papers_support() -> None:
    es3 = load_catalogs([ES]).lookup("ES 3x50")
    assert es3.parallel_of == ("ES 1x50", 3)
    for got, paper in zip(es3.stiffness, (8e5, 1.5e6, 1e6), strict=True):
        assert abs(got - paper) <= 1e-12 * paper
    for got, paper in zip(es3.damping, (1500.0, 4000.0, 1500.0), strict=True):
        assert abs(got - paper) <= 1e-12 * paper
    assert es3.shore_a == 50.0


@pytest.mark.parametrize("count", [2, 3, 4])
def test_es_nx50_is_n_times_es_1x50(count: int) -> None:
    catalog = load_catalogs([ES])
    one, many = catalog.lookup("ES 1x50"), catalog.lookup(f"ES {count}x50")
    assert many.parallel_of == ("ES 1x50", count)
    assert many.stiffness == pytest.approx([count * v for v in one.stiffness], rel=1e-15)
    assert many.damping == pytest.approx([count * v for v in one.damping], rel=1e-15)
    assert many.load_range == pytest.approx([count * v for v in one.load_range], rel=1e-15)
    assert many.force_deflection is not None and one.force_deflection is not None
    for (d, f), (d1, f1) in zip(many.force_deflection, one.force_deflection, strict=True):
        assert d == d1 and f == pytest.approx(count * f1, rel=1e-15)
    assert (many.dynamic_ratio, many.shore_a) == (one.dynamic_ratio, one.shore_a)


def test_es_1x50_is_a_third_of_the_paper() -> None:
    t = es1()
    assert t.stiffness == pytest.approx((8e5 / 3, 1.5e6 / 3, 1e6 / 3), rel=1e-15)
    assert t.damping == pytest.approx((500.0, 4000.0 / 3, 500.0), rel=1e-15)
    assert (t.shore_a, t.dynamic_ratio) == (50.0, DYNAMIC_RATIO)


def test_curve_starts_at_zero_and_increases_strictly() -> None:
    points = np.array(es1().force_deflection)
    assert 6 <= len(points) <= 10
    assert tuple(points[0]) == (0.0, 0.0)
    assert np.all(np.diff(points[:, 0]) > 0) and np.all(np.diff(points[:, 1]) > 0)


def test_curve_is_progressive() -> None:
    t = es1()
    points = np.array(t.force_deflection)
    secants = np.diff(points[:, 1]) / np.diff(points[:, 0])
    assert np.all(np.diff(secants) > 0)  # the points themselves stiffen
    d = np.linspace(0.0, points[-1, 0], 2001)
    tangent = curve_of(t).derivative()(d)
    assert np.all(np.diff(tangent) >= -1e-9 * tangent.max())  # and so does the interpolant
    assert tangent[-1] > 1.5 * tangent[0]


@pytest.mark.parametrize("load", [4100.0, F_REF])
def test_operating_stiffness_at_the_lathe_load_is_the_papers(load: float) -> None:
    """slope x dynamic_ratio at about 4.1 kN per element gives back c_y / 3 = 5e5 N/m."""
    t = es1()
    k = slope_at_load(t, load) * t.dynamic_ratio
    assert abs(k - K_DYN) <= 0.02 * K_DYN
    if load == F_REF:  # by construction, up to rounding and interpolation
        assert k == pytest.approx(K_DYN, rel=1e-3)


def test_curve_follows_the_stated_neo_hookean_derivation() -> None:
    """F(d) = C H / 3 (lambda^-2 - lambda), lambda = 1 - d/H, fixed by F(0.15 H) = F_ref and
    F'(0.15 H) = 5e5 / 1.3, as the source of ES 1x50 says; points rounded to 6 digits."""
    k_s = K_DYN / DYNAMIC_RATIO
    lam = 0.85
    c = 3.0 * k_s / (1.0 + 2.0 * lam**-3)
    h = 3.0 * F_REF / (c * (lam**-2 - lam))
    assert c == pytest.approx(271068, rel=5e-6) and h == pytest.approx(0.0850392, rel=5e-6)

    def force(strain: float) -> float:
        lam = 1.0 - strain
        return c * h / 3.0 * (lam**-2 - lam)

    t = es1()
    assert len(t.force_deflection) == len(STRAINS)
    for (d, f), strain in zip(t.force_deflection, STRAINS, strict=True):
        assert d == pytest.approx(strain * h, rel=5e-6, abs=0.0)
        assert f == pytest.approx(force(strain), rel=5e-6, abs=0.0)
    # load range: static compression 10 % to 20 % of the model height
    assert t.load_range == pytest.approx((force(0.10), force(0.20)), rel=5e-6)
    assert t.load_range[0] < F_REF < t.load_range[1]


def test_the_lathe_of_the_paper_is_inside_the_load_range() -> None:
    """Per-element loads of problems/lathe.toml, by statics (the layout is symmetric in z, so
    the two load pairs follow from the force and moment balance alone, whatever the stiffness)."""
    problem = load_problem(LATHE)
    masses = [b.density * math.prod(b.box.size) for b in problem.bodies]
    weight = sum(masses) * G
    x_cog = sum(m * b.box.center[0] for m, b in zip(masses, problem.bodies, strict=True))
    x_cog /= sum(masses)
    xs = sorted({m.at[0] for m in problem.mounts})
    assert len(xs) == 2 and len(problem.mounts) == 4
    (x1, x2) = xs
    # two mounts at x1 carry f1 each, two at x2 carry f2: 2 f1 + 2 f2 = W, 2 f1 x1 + 2 f2 x2 = W x
    f2 = weight / 2 * (x_cog - x1) / (x2 - x1)
    f1 = weight / 2 - f2
    lo, hi = es1().load_range
    for load in (f1 / 3, f2 / 3):  # three ES 1x50 per ES 3x50
        assert lo < load < hi
    assert (f1 + f2) / 6 == pytest.approx(F_REF, rel=1e-9)
