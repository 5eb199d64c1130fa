"""Cost of our fluid step against the node count (a benchmark, not a test).

    target/peer-venv/bin/python examples/peer/scaling.py [ROUNDS]      (after examples/peer/run.sh)

Times the bodiless shear box from 40 x 20 x 40 to 240 x 120 x 240 (f64, 2 threads), the sizes
interleaved in each round, and writes the nanoseconds per node and step (median, min, max) to
docs/data/kernel_scaling.csv and the chart docs/kernel_scaling.png. A cost that is linear in
the node count gives a flat line.
"""

import csv
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OURS = ROOT / "target" / "release" / "examples" / "peer_ours"
SIZES = [40, 80, 120, 160, 200, 240]


def run(l, steps):
    domain = f"{l}x{l // 2}x{l}"
    out = subprocess.run([str(OURS), "fluid", "shear", "f64", "2", str(steps), domain], capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    return 1e3 / r["mlups"]  # ns per node and step


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    load = os.getloadavg()[0]
    samples = {l: [] for l in SIZES}
    for _ in range(rounds):
        for l in SIZES:
            # About 3 s of stepping at every size.
            steps = max(10, int(3e7 / (l * l * l / 2)))
            samples[l].append(run(l, steps))
    rows = [dict(size=f"{l}x{l // 2}x{l}", nodes=l * l * l // 2, median=statistics.median(v), min=min(v), max=max(v)) for l, v in samples.items()]
    with open(ROOT / "docs" / "data" / "kernel_scaling.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["size", "nodes", "median", "min", "max"])
        w.writeheader()
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    n = [r["nodes"] for r in rows]
    ax.errorbar(n, [r["median"] for r in rows], yerr=[[r["median"] - r["min"] for r in rows], [r["max"] - r["median"] for r in rows]], marker="o", capsize=3)
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("nodes of the shear box L x L/2 x L")
    ax.set_ylabel("ns per node and step (median, min-max)")
    ax.set_title(f"Fluid step cost, f64, 2 threads ({rounds} rounds, load {load:.1f})")
    fig.tight_layout()
    fig.savefig(ROOT / "docs" / "kernel_scaling.png", dpi=110)
    for r in rows:
        print(f"{r['size']:>12} {r['nodes']:>9} {r['median']:7.1f} ns ({r['min']:.1f}-{r['max']:.1f})")


if __name__ == "__main__":
    main()
