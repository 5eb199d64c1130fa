"""Stability map over (G, nu) at R = 6, Re = 0.1, with the pre-flight K1 limit line, the
longer re-runs of chosen points, and the fluid-only controls.
Usage: .venv/bin/python examples/plots/stability_map.py
Reads docs/data/stability_map.csv, stability_map_points.csv, stability_controls.csv
(the last two if present). Writes docs/stability_map.png."""
import csv, os
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rs = list(csv.DictReader(open("docs/data/stability_map.csv")))
pts = list(csv.DictReader(open("docs/data/stability_map_points.csv"))) if os.path.exists("docs/data/stability_map_points.csv") else []
ctl = list(csv.DictReader(open("docs/data/stability_controls.csv"))) if os.path.exists("docs/data/stability_controls.csv") else []
mark = {"stable": ("o", "g"), "watchdog": ("x", "r"), "refused": ("s", "0.5")}
fig, axs = plt.subplots(1, 2 if ctl else 1, figsize=(13 if ctl else 7, 5), squeeze=False)
ax = axs[0][0]
seen = set()
def draw(rows, size, suffix, dy):
    for r in rows:
        g, nu = float(r["G"]), float(r["nu"])
        m, c = mark[r["verdict"]]
        lab = (r["verdict"] + suffix) if (r["verdict"] + suffix) not in seen else None
        seen.add(r["verdict"] + suffix)
        ax.scatter(g, nu, marker=m, c=c, s=size, label=lab, alpha=0.9 if suffix == "" else 0.6)
        v2 = r["verdict_without_preflight"]
        if r["verdict"] == "refused":
            txt = ("would be stable" if v2 == "stable" else "would fail") if suffix == "" else ("ok" if v2 == "stable" else "fails") + f"@{r['steps']}"
            ax.annotate(txt, (g, nu), textcoords="offset points", xytext=(4, dy), fontsize=7, rotation=0 if suffix == "" else -35,
                        color="g" if v2 == "stable" else "r")
        elif r["verdict"] == "watchdog":
            ax.annotate(f"step {int(float(r['area_or_fail_step'])) + 1}", (g, nu), textcoords="offset points", xytext=(6, dy), fontsize=7, color="r")
steps = rs[0].get("steps", "600")
draw(rs, 90, "", 6)
if pts:
    draw(pts, 30, f" ({pts[0]['steps']} steps)", -12)
lim = float(rs[0]["k1_limit"])
nus = np.linspace(0.02, 0.6, 100)
ax.plot(0.1 * nus**2 / (6 * lim), nus, "k--", label=f"pre-flight K¹ = {lim:.3f} (K¹ = Re ν²/(R G))")
ax.set_xscale("log")
ax.set(xlabel="G = μΓR/K¹", ylabel="ν = μ_A", title=f"R = 6 (level 3), Re = 0.1, shear, {steps} steps (big markers)")
ax.legend(fontsize=7, loc="upper left")
if ctl:
    a = axs[0][1]
    for r in ctl:
        nu = float(r["nu"]); y = 0 if r["shape"] == "none" else 1
        m, c = mark[r["verdict"]]
        a.scatter(nu, y, marker=m, c=c, s=90)
        txt = f"|u|max={float(r['max_velocity']):.3f}" if r["verdict"] == "stable" else f"stopped after step {r['steps']}"
        a.annotate(txt, (nu, y), textcoords="offset points", xytext=(-20, 10), fontsize=7, rotation=20)
    a.set_yticks([0, 1], ["no body", "sphere G=0.1"]); a.set_ylim(-0.5, 1.8)
    a.set(xlabel="ν", title=f"controls: shear Re = 0.1, R = 6 domain, {ctl[0]['steps'] if ctl[0]['verdict']=='stable' else ''} steps max")
fig.tight_layout()
fig.savefig("docs/stability_map.png", dpi=110)
print("wrote docs/stability_map.png")
