"""Results in Python: ``.plot(kind)`` draws the result's own numbers, ``_repr_html_`` shows
them, and the package documents itself (``help(mountopt)`` is a map, numpydoc, type hints).
"""

from __future__ import annotations

import inspect
import pydoc

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

import mountopt
from mountopt.report.plots import KINDS

from .conftest import PROBLEMS

matplotlib.use("Agg")

DESIGN_KINDS = ("bode", "spectra", "force_ratio", "modes", "frequencies", "floor_response")


@pytest.fixture(scope="module")
def lathe_result(lathe):
    return mountopt.analyze(lathe)


@pytest.fixture(scope="module")
def tram_result():
    return mountopt.analyze(mountopt.load_problem(PROBLEMS / "precision-machine-tram.toml"))


def _lines(fig: Figure) -> list[np.ndarray]:
    return [np.asarray(line.get_ydata(), float) for ax in fig.axes for line in ax.get_lines()]


def test_every_design_kind_is_drawn(lathe_result, tram_result):
    assert set(DESIGN_KINDS) <= set(KINDS)
    for kind in DESIGN_KINDS:
        result = tram_result if kind == "floor_response" else lathe_result
        fig = result.plot(kind)
        assert isinstance(fig, Figure) and fig.axes, kind
        assert any(len(y) > 1 for y in _lines(fig)), kind


def test_force_ratio_figure_draws_the_result(lathe_result):
    fig = lathe_result.plot("force_ratio")
    response = lathe_result.responses[0]
    drawn = _lines(fig)
    expected = [np.asarray(response.total_force_ratio)] + [
        np.asarray(m.force_ratio["y"]) for m in response.mounts
    ]
    for curve in expected:  # each curve of the result is one line of the figure
        assert any(y.shape == curve.shape and np.array_equal(y, curve) for y in drawn)


def test_bad_kinds_say_what_is_possible(lathe_result):
    with pytest.raises(ValueError, match=r"unknown figure kind 'bodee'.*bode"):
        lathe_result.plot("bodee")
    with pytest.raises(ValueError, match="floor"):
        lathe_result.plot("floor_response")  # the lathe has no floor excitation


def test_html_shows_the_numbers(lathe_result):
    html = lathe_result._repr_html_()
    for mode in lathe_result.modes[:6]:
        assert f"{mode.frequency_hz:.4g}" in html
    for mount in lathe_result.mounts:
        assert f">{mount.name}<" in html and f"{mount.static_load_n / 1e3:.4g}" in html
    assert ("NOT isolated" in html) == (lathe_result.isolation.ok is False)


def test_html_escapes_names(lathe):
    data = lathe.to_dict()
    data["name"] = "<script>alert(1)</script>"
    html = mountopt.analyze(mountopt.Problem.from_dict(data))._repr_html_()
    assert "<script>" not in html and "&lt;script&gt;" in html


def test_solve_result_html(lathe_select):
    result = mountopt.solve(lathe_select)
    html = result._repr_html_()
    assert result.status in html and f"{result.objective:.4g}" in html
    for mount in result.mounts:
        assert f">{mount.type}<" in html


def test_help_is_a_map_of_every_exported_name():
    text = pydoc.render_doc(mountopt, renderer=pydoc.plaintext)
    doc = mountopt.__doc__
    for name in mountopt.__all__:
        assert name in doc, f"{name} is missing from the map in mountopt's docstring"
        assert name in text
    for method in (
        "from_dict",
        "to_dict",
        "with_types",
        "with_positions",
        "with_stiffness_scale",
        "plot",
    ):
        assert method in doc


PUBLIC_CALLABLES = [
    mountopt.analyze,
    mountopt.load_problem,
    mountopt.load_catalog,
    mountopt.shipped_catalogs,
    mountopt.solve,
    mountopt.sweep,
    mountopt.pareto_front,
    mountopt.tolerance_study,
    mountopt.Problem.from_dict,
    mountopt.Problem.to_dict,
    mountopt.Problem.with_types,
    mountopt.Problem.with_positions,
    mountopt.Problem.with_stiffness_scale,
    mountopt.Catalog.from_dict,
    mountopt.AnalysisResult.plot,
]


@pytest.mark.parametrize("func", PUBLIC_CALLABLES, ids=lambda f: f.__qualname__)
def test_public_callables_are_typed_and_numpydoc(func):
    doc = inspect.getdoc(func) or ""
    signature = inspect.signature(func)
    assert "Returns\n-------" in doc
    params = [p for p in signature.parameters if p not in ("self", "cls")]
    if params:
        assert "Parameters\n----------" in doc
        for name in params:
            assert signature.parameters[name].annotation is not inspect.Parameter.empty, name
            assert name in doc.split("Returns")[0], f"{name} is not documented"
    assert signature.return_annotation is not inspect.Signature.empty
