#!/usr/bin/env python3
"""Sweep the capillary-like number G on a tiny shear scene and write the steady D_xz to a CSV.

Shows scripting with the Python module: one `capsule_lbm.Simulation` per value, run in a
thread pool (`step` releases the GIL, so the runs proceed side by side), stepped until D_xz
settles, then one CSV row each (status "steady", "t_max" if it did not settle in time, or "unstable"
with the last good values when the watchdog stopped it).

    .venv/bin/python -m pip install .          # once, from the repository root
    .venv/bin/python examples/python_sweep.py --out sweep.csv
    .venv/bin/python examples/python_sweep.py --G 0.1 0.2 0.4 0.8 --t-max 6 --out sweep.csv

The scene is deliberately coarse (R = 4, 24×16×24, 66 vertices) so that the sweep takes about
a minute; its numbers show the trend (D_xz rising with G), not converged physics: on so coarse a
membrane V/V0 drifts upward over a few t* (see the volume column).
"""

import argparse
import csv
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import capsule_lbm

BASE = {"scene": "shear", "radius": 4, "domain": [24, 16, 24], "Re": 0.1, "nu": 0.3, "mesh_level": 2,
        # Each run uses one worker thread; the pool below runs the values side by side.
        "threads": 1}


def run(g, t_max, dt, tol):
    """Runs one G until |ΔD_xz| over one `dt` falls below `tol` (or t* = t_max)."""
    sim = capsule_lbm.Simulation(dict(BASE, G=g))
    start = time.perf_counter()
    previous = sim.D_xz
    status = "t_max"
    try:
        while sim.time < t_max:
            sim.step(dt)
            if sim.time > 1.0 and abs(sim.D_xz - previous) < tol:
                status = "steady"
                break
            previous = sim.D_xz
    except capsule_lbm.UnstableError as e:  # the row keeps the last good values
        status = "unstable"
        print(f"G = {g}: {e}", file=sys.stderr)
    return {
        "G": g,
        "t_star": round(sim.time, 9),
        "steps": sim.steps,
        "D_xz": sim.D_xz,
        "inclination_over_pi": sim.inclination / 3.141592653589793,
        "area": sim.area,
        "volume": sim.volume,
        "status": status,
        "wall_s": round(time.perf_counter() - start, 2),
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--G", type=float, nargs="+", default=[0.75, 1.0, 1.5], help="values of G (default 0.75 1 1.5; below about 0.7 this scene is refused as too stiff)")
    p.add_argument("--t-max", type=float, default=4.0, help="largest scene time t* per run (default 4)")
    p.add_argument("--dt", type=float, default=0.25, help="t* between steadiness checks (default 0.25)")
    p.add_argument("--tol", type=float, default=1e-3, help="steady when |ΔD_xz| per dt < tol (default 1e-3)")
    p.add_argument("--workers", type=int, default=2, help="runs at the same time (default 2)")
    p.add_argument("--out", default="python_sweep.csv", help="CSV file to write (default python_sweep.csv)")
    a = p.parse_args()

    try:
        with ThreadPoolExecutor(max_workers=a.workers) as pool:
            rows = list(pool.map(lambda g: run(g, a.t_max, a.dt, a.tol), a.G))
    except ValueError as e:  # an invalid scene: the message names the key and its range
        sys.exit(f"python_sweep: {e}")

    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"G = {r['G']:<6g} D_xz = {r['D_xz']:.4f}  θ/π = {r['inclination_over_pi']:.3f}  "
              f"t* = {r['t_star']:g} ({r['status']})  {r['wall_s']} s")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
