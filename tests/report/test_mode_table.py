"""The mode table marks internal (joint) modes, the same way in terminal, HTML and Markdown.

The reference is computed here, from the problem file alone: box masses and inertias, the
mass-metric fit of a rigid motion of the whole machine (kinetic energy of the fit over the
mode's) and the strain energy of the four mounts (catalogue stiffness times the displacement
of the mount point, u = t + φ × (P − C)) over the mode's total, ω² for a mass-normalised
shape. Nothing of mountopt's energy code is used.
"""

from __future__ import annotations

import io
import re
from html import escape

import numpy as np
import pytest
from rich.console import Console

import mountopt
from mountopt.report.html import analysis_tables, table_html, table_markdown
from mountopt.report.tables import render_analysis
from mountopt.report.units import DisplayUnits

ES_3X50 = np.array([8e5, 1.5e6, 1e6])  # N/m along local x, y, z (catalogs/es.toml)


def _box_inertia(mass: float, size) -> np.ndarray:
    a, b, c = size
    return mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])


@pytest.fixture(scope="module")
def reference(lathe):
    """Per mode: (rigid fit, mounts' share of the strain energy), from first principles."""
    result = mountopt.analyze(lathe)
    raw = lathe.to_dict()
    bodies = raw["bodies"]
    masses = np.array([b["density"] * np.prod(b["box"]["size"]) for b in bodies])
    centres = np.array([b["box"]["center"] for b in bodies], dtype=float)
    inertia = [_box_inertia(m, b["box"]["size"]) for m, b in zip(masses, bodies, strict=True)]
    cog = (masses[:, None] * centres).sum(axis=0) / masses.sum()
    # kept coordinates per body: y, rx, rz; kinetic energy weights m, I_x, I_z
    weights = np.concatenate([[m, i[0], i[2]] for m, i in zip(masses, inertia, strict=True)])
    # rigid motion (y, rx, rz) at the machine's CoG: body CoG y = y + rz dx − rx dz
    rigid = np.vstack(
        [[[1, -(c[2] - cog[2]), c[0] - cog[0]], [0, 1, 0], [0, 0, 1]] for c in centres]
    )
    w = np.diag(weights)
    pedestal = next(i for i, b in enumerate(bodies) if b["name"] == "pedestal")
    out = []
    for mode in result.modes:
        phi = np.asarray(mode.shape)
        q = np.linalg.solve(rigid.T @ w @ rigid, rigid.T @ w @ phi)
        fit = (rigid @ q) @ w @ (rigid @ q) / (phi @ w @ phi)
        y, rx, rz = phi[3 * pedestal : 3 * pedestal + 3]
        mount_energy = 0.0
        for m in raw["mounts"]:
            d = np.asarray(m["at"], dtype=float) - centres[pedestal]
            u = np.array([-rz * d[1], y + rz * d[0] - rx * d[2], rx * d[1]])
            mount_energy += ES_3X50 @ u**2
        omega2 = (2 * np.pi * mode.frequency_hz) ** 2
        out.append((fit, mount_energy / omega2))
    return result, out


def _rows_from_markdown(text: str) -> list[list[str]]:
    block = text.split("**Undamped modes", 1)[1]
    rows = [line for line in block.splitlines() if line.startswith("| ")][1:]
    return [[c.strip() for c in r.strip("|").split("|")] for r in rows]


def test_reference_reproduces_the_machine_fit_of_the_result(reference):
    """The independent fit equals the result's rigid_fit (to 1e-6: same least squares, no
    iteration), so the table can be judged against it."""
    result, ref = reference
    for mode, (fit, _) in zip(result.modes, ref, strict=True):
        assert mode.rigid_fit == pytest.approx(fit, abs=1e-6)


def test_164_hz_mode_is_internal_although_its_rigid_fit_is_large(reference):
    """The regression: mode 2 (164 Hz) fits a rigid rz turn to 86 % yet the mounts hold well
    under 1 % of its strain energy: it is a joint mode and must not read "rz 100 %"."""
    result, ref = reference
    fit, in_mounts = ref[1]
    assert 160 < result.modes[1].frequency_hz < 170
    assert fit > 0.5 and in_mounts < 0.01
    assert ref[0][1] > 0.99  # the 5.5 Hz bounce: the mounts hold its strain energy


def test_terminal_html_and_markdown_mark_the_same_modes(reference):
    """In every renderer a mode reads "internal" exactly when the mounts hold < 50 % of its
    strain energy (reference), and its rigid-fit and in-mounts cells round the reference."""
    result, ref = reference
    console = Console(file=io.StringIO(), width=200, record=True)
    render_analysis(result, console)
    terminal = console.export_text()
    tables = analysis_tables(result, DisplayUnits())
    modes = next(t for t in tables if t.title.startswith("Undamped modes"))
    markdown_rows = _rows_from_markdown(table_markdown(modes))
    page = table_html(modes)
    assert len(markdown_rows) == len(modes.rows) >= 6
    for r, row in enumerate(markdown_rows):
        fit, in_mounts = ref[r]
        internal = bool(in_mounts < 0.5)
        assert (row[3] == "internal") is internal
        assert row[4] == ("–" if internal else f"{100 * result.modes[r].dominant_share:.0f} %")
        assert row[5] == f"{100 * fit:.0f} %"
        assert row[6] == f"{100 * in_mounts:.0f} %"
        line = re.search(rf"│ +{r + 1} │ +{row[1]} │.*", terminal)
        assert line is not None, f"mode {r + 1} missing from the terminal table"
        cells = [c.strip() for c in line.group(0).strip("│").split("│")]
        assert cells[: len(row)] == row
        html_row = "".join(
            f'<td class="num">{escape(c)}</td>' if modes.aligned(j) else f"<td>{escape(c)}</td>"
            for j, c in enumerate(row)
        )
        assert html_row in page
    assert "internal: the mounts hold less than 50 %" in terminal
    assert "internal: the mounts hold less than 50 %" in page
