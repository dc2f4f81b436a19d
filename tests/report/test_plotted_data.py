"""Figures hold the analysis' numbers: line data read back from the artists.

The file-level tests (test_report.py: both formats written, PNG not blank, SVG holds paths)
prove only that something was drawn; these read the drawn data and compare it with
:func:`mountopt.analyze` (spectra, frequency chart) or with the measured channels and the
model (comparison figure), so a figure that plots the wrong axis, unit, mount or mode fails.
Tolerances: the figures plot the result's own floats (unit factor 1e3 for mm), so equality
to 1e-12 relative; matplotlib stores them as float64.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba

import mountopt
from mountopt.report.plots import (
    ChannelOverlay,
    comparison_figure,
    frequency_chart_figure,
    spectra_figure,
)

from .conftest import ROOT

LATHE = ROOT / "problems" / "lathe.toml"


@pytest.fixture(scope="module")
def lathe_result():
    return mountopt.analyze(mountopt.load_problem(LATHE))


def _curves(ax, n: int) -> list:
    """The lines of an axes with n points (the response curves, not markers or spans)."""
    return [line for line in ax.get_lines() if len(line.get_xdata()) == n]


def test_spectra_panels_are_the_vertical_displacement_of_their_mount_in_mm(lathe_result):
    fig = spectra_figure(lathe_result, "mm")
    response = lathe_result.responses[0]
    freq = np.asarray(response.frequency_hz)
    panels = {ax.get_title(): ax for ax in fig.axes if ax.get_visible()}
    for m in response.mounts:
        ax = panels[f"mount {m.name}"]
        (curve,) = _curves(ax, len(freq))
        expected = 1e3 * np.asarray(m.displacement_m["y"])
        np.testing.assert_allclose(curve.get_xdata(), freq, rtol=1e-12)
        np.testing.assert_allclose(curve.get_ydata(), expected, rtol=1e-12)
        # the peak marker sits on the curve's maximum
        markers = [line for line in ax.get_lines() if len(line.get_xdata()) == 1]
        peak = int(np.argmax(expected))
        assert any(
            np.isclose(line.get_xdata()[0], freq[peak])
            and np.isclose(line.get_ydata()[0], expected[peak])
            for line in markers
        )


def test_frequency_chart_draws_every_mode_and_colours_the_offending_red(lathe_result):
    fig = frequency_chart_figure(lathe_result)
    ax = fig.axes[0]
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    drawn = np.array([segment[0, 0] for segment in lines.get_segments()])
    colours = lines.get_colors()
    freqs = np.array([m.frequency_hz for m in lathe_result.modes])
    window = lathe_result.isolation.window_hz
    upper = 3.0 * window[1]
    expected = freqs[(freqs > 0) & (freqs <= upper)]
    np.testing.assert_allclose(drawn, expected, rtol=1e-12)
    offending = set(lathe_result.isolation.offending_hz)
    assert offending  # the 6-DOF lathe is not isolated: red lines must exist
    red = np.array(to_rgba("tab:red"))
    assert len(colours) == len(drawn)  # one colour per line, not one for all
    for f, colour in zip(drawn, colours, strict=True):
        assert np.allclose(colour, red) is (f in offending)
    hidden = int(np.sum(freqs > upper))
    assert f"({hidden} modes above {upper:.0f} Hz not drawn)" in ax.get_title()


def test_comparison_figure_overlays_the_measured_channel_on_the_model(lathe, perturbed_frfs):
    result = mountopt.analyze(lathe)
    response = result.responses[0]
    amplitude = lathe.to_dict()["excitations"][0]["amplitude"]
    overlays = []
    for frf in perturbed_frfs[:2]:
        freq, disp = frf.displacement(amplitude)
        overlays.append(
            ChannelOverlay(
                frf.channel, "y", freq, disp, frf.displacement_phase_deg(amplitude), None, None
            )
        )
    fig = comparison_figure(result, overlays, "mm")
    by_title = {ax.get_title(): ax for ax in fig.axes if ax.get_title()}
    model = {m.name: m for m in response.mounts}
    for o in overlays:
        ax = by_title[f"mount {o.mount}, y"]
        lines = {line.get_label(): line for line in ax.get_lines()}
        np.testing.assert_allclose(
            lines["model"].get_ydata(),
            1e3 * np.asarray(model[o.mount].displacement_m["y"]),
            rtol=1e-12,
        )
        np.testing.assert_allclose(lines["measured"].get_xdata(), o.frequency_hz, rtol=1e-12)
        np.testing.assert_allclose(
            lines["measured"].get_ydata(), 1e3 * o.displacement_m, rtol=1e-12
        )
        # the measurement (stiffness × 1.1) peaks above the model: the overlay is not the model
        assert (
            o.frequency_hz[np.argmax(o.displacement_m)]
            > response.frequency_hz[int(np.argmax(model[o.mount].displacement_m["y"]))]
        )
