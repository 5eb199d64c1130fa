"""Time to solution (t* = 4) of the paper's shear case against nodes and threads.
Usage: python examples/plots/scaling.py   (reads docs/data/scaling.csv, writes docs/scaling.png)"""
import csv
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open("docs/data/scaling.csv")))
fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
for th, mk in (("1", "o"), ("2", "s")):
    rs = [r for r in rows if r["threads"] == th]
    n = [float(r["nodes"]) for r in rs]
    ax[0].loglog(n, [float(r["ms_per_step"]) for r in rs], mk + "-", label=f"{th} thread(s)")
    ax[1].loglog([float(r["nodes"]) * float(r["steps_to_t4"]) for r in rs], [float(r["time_to_t4_s"]) for r in rs], mk + "-", label=f"{th} thread(s)")
    for r in rs:
        ax[1].annotate(f"R={float(r['R']):g} L{r['mesh_level']}", (float(r["nodes"]) * float(r["steps_to_t4"]), float(r["time_to_t4_s"])), fontsize=7)
n0 = min(float(r["nodes"]) for r in rows)
ref = [r for r in rows if r["threads"] == "1"][0]
xs = [n0, max(float(r["nodes"]) for r in rows)]
ax[0].loglog(xs, [float(ref["ms_per_step"]) * x / n0 for x in xs], "k:", lw=0.8, label="∝ nodes")
ax[0].set(xlabel="lattice nodes", ylabel="ms per step", title="cost of a step (shear + capsule)")
ax[1].set(xlabel="node updates to t* = 4 (nodes × steps, ∝ R⁵)", ylabel="time to t* = 4 (s)", title="time to solution, Re = 0.025, ν = 0.3")
for a in ax:
    a.legend(fontsize=8)
    a.grid(True, which="both", lw=0.3)
fig.tight_layout()
fig.savefig("docs/scaling.png", dpi=110)
print("wrote docs/scaling.png")
