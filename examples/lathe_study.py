"""A design study of the paper's lathe from Python (docs/api.md walks through it).

Load the lathe, change the mount types in code, re-analyse, sweep every catalogue
combination, keep the feasible designs, take the Pareto front, run a tolerance study on the
best few and plot the most robust one. Writes ``summary.json`` and a figure to ``--out``.

    python examples/lathe_study.py --out study-output
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mountopt

HERE = Path(__file__).resolve().parent
LATHE = HERE.parent / "problems" / "lathe-select.toml"


def main(out: Path) -> dict:
    """Run the study; return (and write to ``out/summary.json``) what it found."""
    out.mkdir(parents=True, exist_ok=True)

    # 1. The lathe as written: four ES 3x50 (the paper's design).
    problem = mountopt.load_problem(LATHE)
    as_written = mountopt.analyze(problem)
    print(f"as written: f1 = {as_written.modes[0].frequency_hz:.3f} Hz, "
          f"isolated: {as_written.isolation.ok}, "
          f"transmissibility {as_written.transmissibility:.4f}")

    # 2. Change the types in code (under the heavy headstock, M1 and M4) and re-analyse.
    stiffer = problem.with_types({"M1": "ES 4x50", "M4": "ES 4x50"})
    edited = mountopt.analyze(stiffer)
    print(f"M1, M4 = ES 4x50: f1 = {edited.modes[0].frequency_hz:.3f} Hz, "
          f"transmissibility {edited.transmissibility:.4f}")

    # 3. Every combination of the candidate types, one row per design.
    table = mountopt.sweep(problem)
    feasible = table[table["feasible"]]
    print(f"sweep: {len(table)} designs, {len(feasible)} feasible")

    # 4. The Pareto front: low floor force against low static deflection.
    objectives = ["transmissibility", "deflection_max_m"]
    front = mountopt.pareto_front(feasible, objectives)
    print(f"Pareto front: {len(front)} designs")
    print(front[["design", "M1", "M2", *objectives]].to_string(index=False))

    # 5. Rubber scatter: each mount ±15 % stiffness, 200 samples, on the three best.
    best = front.sort_values("transmissibility").head(3)
    study = mountopt.tolerance_study(problem, best, tolerance=0.15, samples=200, seed=1)
    print(study[["design", "M1", "M2", "objective", "worst_objective", "feasible_share"]]
          .to_string(index=False))

    # 6. The most robust of them: largest feasible share, then lowest worst case.
    robust = study.sort_values(["feasible_share", "worst_objective"],
                               ascending=[False, True]).iloc[0]
    types = {m.name: robust[m.name] for m in problem.mounts}
    chosen = mountopt.analyze(problem.with_types(types))
    figure = chosen.plot("force_ratio")
    figure.savefig(out / "robust-force-ratio.png", dpi=100)
    print(f"chosen: {types}, figure {out / 'robust-force-ratio.png'}")

    summary = {
        "as_written": {"f1_hz": as_written.modes[0].frequency_hz,
                       "transmissibility": as_written.transmissibility},
        "edited": {"types": {"M1": "ES 4x50", "M4": "ES 4x50"},
                   "f1_hz": edited.modes[0].frequency_hz,
                   "transmissibility": edited.transmissibility},
        "designs": len(table),
        "feasible": len(feasible),
        "front": [int(d) for d in front["design"]],
        "study": study[["design", "worst_objective", "feasible_share"]].to_dict("records"),
        "chosen": {"design": int(robust["design"]), "types": types,
                   "transmissibility": chosen.transmissibility},
        "figure": str(out / "robust-force-ratio.png"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("study-output"))
    main(parser.parse_args().out)
