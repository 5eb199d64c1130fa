#!/usr/bin/env python3
"""Sweep the capillary-like number G on a tiny shear scene and write the steady D_xz to a CSV.

Shows scripting with the Python module: one `capsule_lbm.Simulation` per value, run in a
thread pool (`step` releases the GIL, so the runs proceed side by side), stepped until D_xz
settles, then one CSV row each.

    .venv/bin/python -m pip install .          # once, from the repository root
    .venv/bin/python examples/python_sweep.py --out sweep.csv
    .venv/bin/python examples/python_sweep.py --G 0.1 0.2 0.4 0.8 --t-max 6 --out sweep.csv

The scene is deliberately coarse (R = 4, 24×16×24, 66 vertices) so that the sweep takes about
a minute; its numbers show the trend (D_xz rising with G), not converged physics.
"""

import argparse
import csv
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import capsule_lbm

BASE = {"scene": "shear", "radius": 4, "domain": [24, 16, 24], "Re": 0.1, "nu": 0.1, "mesh_level": 2,
        # Each run uses one worker thread; the pool below runs the values side by side.
        "threads": 1}


def run(g, t_max, dt, tol):
    """Runs one G until |ΔD_xz| over one `dt` falls below `tol` (or t* = t_max)."""
    sim = capsule_lbm.Simulation(dict(BASE, G=g))
    start = time.perf_counter()
    previous = sim.D_xz
    steady = False
    while sim.time < t_max:
        sim.step(dt)
        if sim.time > 1.0 and abs(sim.D_xz - previous) < tol:
            steady = True
            break
        previous = sim.D_xz
    return {
        "G": g,
        "t_star": round(sim.time, 9),
        "steps": sim.steps,
        "D_xz": sim.D_xz,
        "inclination_over_pi": sim.inclination / 3.141592653589793,
        "area": sim.area,
        "volume": sim.volume,
        "steady": steady,
        "wall_s": round(time.perf_counter() - start, 2),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--G", type=float, nargs="+", default=[0.1, 0.2, 0.4], help="values of G (default 0.1 0.2 0.4)")
    p.add_argument("--t-max", type=float, default=3.0, help="largest scene time t* per run (default 3)")
    p.add_argument("--dt", type=float, default=0.125, help="t* between steadiness checks (default 0.125)")
    p.add_argument("--tol", type=float, default=2e-4, help="steady when |ΔD_xz| per dt < tol (default 2e-4)")
    p.add_argument("--workers", type=int, default=2, help="runs at the same time (default 2)")
    p.add_argument("--out", default="python_sweep.csv", help="CSV file to write (default python_sweep.csv)")
    a = p.parse_args()

    try:
        with ThreadPoolExecutor(max_workers=a.workers) as pool:
            rows = list(pool.map(lambda g: run(g, a.t_max, a.dt, a.tol), a.G))
    except ValueError as e:  # an invalid scene: the message names the key and its range
        sys.exit(f"python_sweep: {e}")
    except capsule_lbm.UnstableError as e:
        sys.exit(f"python_sweep: a run blew up: {e}")

    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"G = {r['G']:<6g} D_xz = {r['D_xz']:.4f}  θ/π = {r['inclination_over_pi']:.3f}  "
              f"t* = {r['t_star']:g}{'' if r['steady'] else ' (not steady)'}  {r['wall_s']} s")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
