"""Parameter study: the lathe's rocking frequency against the spacing of its mounts.

The four ES 3x50 stand at x = ±a (z = ±0.2 m); a runs from 0.55 m to 1.0 m (the pedestal's
end). For each spacing the pitching (rocking) mode is the mode with the largest kinetic
energy share in rotation about z. Writes ``rocking.json`` and ``rocking.png`` to ``--out``.

    python examples/rocking_vs_spacing.py --out study-output
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt
import numpy as np

import mountopt

HERE = Path(__file__).resolve().parent
LATHE = HERE.parent / "problems" / "lathe.toml"
HALF_SPACINGS_M = np.linspace(0.55, 1.0, 10)


def at_half_spacing(problem: mountopt.Problem, a: float) -> mountopt.Problem:
    """The lathe with its mounts at x = ±a [m], each keeping its y and z."""
    positions = {}
    for mount in problem.mounts:
        x, y, z = mount.at
        positions[mount.name] = (a if x > 0 else -a, y, z)
    return problem.with_positions(positions)


def rocking_mode(result: mountopt.AnalysisResult) -> int:
    """Index of the suspension mode with the largest kinetic energy share in rotation about z.

    The five bodies are joined by stiff joints (1e9 N/m): the six lowest modes are the
    machine moving on its mounts, the others internal modes above 1 kHz.
    """
    return int(np.argmax([m.kinetic_energy["rz"] for m in result.modes[:6]]))


def main(out: Path) -> dict:
    """Run the study; return (and write to ``out/rocking.json``) the curve."""
    out.mkdir(parents=True, exist_ok=True)
    problem = mountopt.load_problem(LATHE)
    rows = []
    for a in HALF_SPACINGS_M:
        result = mountopt.analyze(at_half_spacing(problem, float(a)))
        k = rocking_mode(result)
        rows.append({"half_spacing_m": float(a), "mode": k + 1,
                     "frequency_hz": result.modes[k].frequency_hz,
                     "rz_share": result.modes[k].kinetic_energy["rz"]})
        print(f"a = {a:.3f} m: rocking mode {k + 1}, {result.modes[k].frequency_hz:.3f} Hz "
              f"({100 * result.modes[k].kinetic_energy['rz']:.0f} % of its energy in rz)")

    fig, ax = plt.subplots(figsize=(6, 3.5), layout="constrained")
    ax.plot([2 * r["half_spacing_m"] for r in rows], [r["frequency_hz"] for r in rows], "o-")
    ax.set_xlabel("mount spacing along x, 2a [m]")
    ax.set_ylabel("rocking frequency [Hz]")
    ax.set_title("Lathe on four ES 3x50: pitching mode against mount spacing", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.savefig(out / "rocking.png", dpi=100)
    plt.close(fig)
    document = {"rows": rows, "figure": str(out / "rocking.png")}
    (out / "rocking.json").write_text(json.dumps(document, indent=2))
    return document


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("study-output"))
    main(parser.parse_args().out)
