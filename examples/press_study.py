"""A design study from scratch: a press on four mounts, from its data to the chosen mounts.

Build the machine in code (``mountopt.model.machines.box_machine``), analyse the design as
first drawn and read what to change (``advise``: verified stiffness changes and moves of the
mounts), apply the suggested move, then sweep every combination of five candidate types,
keep the feasible designs, take the Pareto front, run a tolerance study on the best few,
pick the most robust one, analyse it and plot it. Writes ``summary.json`` and a figure to
``--out``.

    python examples/press_study.py --out press-output
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mountopt
from mountopt.analysis.advice import advise
from mountopt.model.machines import box_machine, corner_points

CANDIDATES = ["ES 1x50", "ES 2x50", "ES 1x50 / 40 ShA", "ES 1x50 / 60 ShA", "ES 1x50 / 70 ShA"]


def press() -> mountopt.Problem:
    """A 1600 kg press, its centre of gravity 0.12 m off-centre, on four mounts."""
    data = box_machine(
        "press on four mounts",
        1600.0,
        [0.12, 0.55, 0.02],
        corner_points(0.7, 0.45),
        size=[1.6, 1.1, 1.0],
        types=CANDIDATES,
        force={"at": [0.12, 1.1, 0.0], "direction": [0.0, 1.0, 0.0], "amplitude": 400.0},
        speed_range=[15.0, 30.0],
        design={"objective": "transmissibility", "max_tilt": "2 mrad"},
    )
    data["catalogs"] = ["es", "es-hardness"]
    for mount in data["mounts"]:
        mount["type"] = "ES 1x50"  # the design as first drawn
    return mountopt.Problem.from_dict(data)


def _checks(result) -> dict:
    return {c.constraint: {"value": c.value, "ok": c.ok} for c in result.design_checks}


def main(out: Path) -> dict:
    """Run the study; return (and write to ``out/summary.json``) what it found."""
    out.mkdir(parents=True, exist_ok=True)

    # 1. The design as first drawn: four ES 1x50. What does the analysis say to change?
    problem = press()
    drawn = mountopt.analyze(problem)
    advice = advise(drawn)
    print(f"as drawn: isolated {drawn.isolation.ok}, tilt {drawn.levelling.tilt_rad:.2e} rad")
    for check in advice.broken:
        print(f"  broken: {check.text()}")
    for move in advice.moves:
        print(f"  move ({move.action}) for {move.constraint}: {move.after.text()}")

    # 2. Apply the centring move (if any) through the problem and re-analyse.
    centring = next((m for m in advice.moves if m.action == "centre"), None)
    moved = problem.with_positions(dict(centring.positions)) if centring else problem
    levelled = mountopt.analyze(moved)
    print(f"moved: tilt {levelled.levelling.tilt_rad:.2e} rad")

    # 3. Every combination of the five candidate types on the moved layout.
    table = mountopt.sweep(moved)
    feasible = table[table["feasible"]]
    print(f"sweep: {len(table)} designs, {len(feasible)} feasible")

    # 4. The Pareto front: low floor-force ratio against low static deflection.
    objectives = ["transmissibility", "deflection_max_m"]
    front = mountopt.pareto_front(feasible, objectives)
    print(f"Pareto front: {len(front)} designs")

    # 5. Rubber scatter: each mount ±15 % stiffness, 100 samples, on the three best.
    best = front.sort_values("transmissibility").head(3)
    study = mountopt.tolerance_study(moved, best, tolerance=0.15, samples=100, seed=3)

    # 6. Pick the most robust (largest feasible share, then lowest worst case), analyse, plot.
    robust = study.sort_values(["feasible_share", "worst_objective"], ascending=[False, True])
    pick = robust.iloc[0]
    types = {m.name: pick[m.name] for m in moved.mounts}
    chosen = mountopt.analyze(moved.with_types(types))
    figure = chosen.plot("force_ratio")
    figure.savefig(out / "press-force-ratio.png", dpi=100)
    print(f"chosen: {types}, transmissibility {chosen.transmissibility:.4f}")

    summary = {
        "drawn": {"checks": _checks(drawn), "broken": [c.constraint for c in advice.broken]},
        "moves": [
            {
                "constraint": m.constraint,
                "action": m.action,
                "positions": dict(m.positions),
                "after": m.after.value,
            }
            for m in advice.moves
        ],
        "moved": {"checks": _checks(levelled), "tilt_rad": levelled.levelling.tilt_rad},
        "designs": len(table),
        "feasible": len(feasible),
        "front": [int(d) for d in front["design"]],
        "study": study[["design", "worst_objective", "feasible_share"]].to_dict("records"),
        "chosen": {
            "design": int(pick["design"]),
            "types": types,
            "transmissibility": chosen.transmissibility,
            "checks": _checks(chosen),
        },
        "figure": str(out / "press-force-ratio.png"),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("press-output"))
    main(parser.parse_args().out)
