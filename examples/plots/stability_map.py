"""Stability map over (G, nu) at R = 6, Re = 0.1, with the pre-flight K1 limit line.
Usage: .venv/bin/python examples/plots/stability_map.py   Writes docs/stability_map.png."""
import csv
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rs = list(csv.DictReader(open("docs/data/stability_map.csv")))
mark = {"stable": ("o", "g"), "watchdog": ("x", "r"), "refused": ("s", "0.5")}
fig, ax = plt.subplots(figsize=(7, 5))
seen = set()
for r in rs:
    g, nu = float(r["G"]), float(r["nu"])
    m, c = mark[r["verdict"]]
    lab = r["verdict"] if r["verdict"] not in seen else None
    seen.add(r["verdict"])
    ax.scatter(g, nu, marker=m, c=c, s=90, label=lab)
    if r["verdict"] == "refused":
        v2 = r["verdict_without_preflight"]
        ax.annotate("would be stable" if v2 == "stable" else "would fail", (g, nu), textcoords="offset points", xytext=(6, 6), fontsize=8,
                    color="g" if v2 == "stable" else "r")
# Pre-flight: K1 = Re nu^2/(R G) <= k1_limit  =>  G >= Re nu^2/(R k1_limit)
lim = float(rs[0]["k1_limit"])
nus = np.linspace(0.02, 0.6, 100)
ax.plot(0.1 * nus**2 / (6 * lim), nus, "k--", label=f"pre-flight K¹ = {lim:.3f}")
ax.set_xscale("log")
ax.set(xlabel="G = μΓR/K¹", ylabel="ν = μ_A", title="R = 6 (level 3), Re = 0.1, shear, streamed coupling")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("docs/stability_map.png", dpi=110)
print("wrote docs/stability_map.png")
