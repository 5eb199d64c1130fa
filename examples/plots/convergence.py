"""Speed against accuracy: error of D_xz (at t* = t_ref, default the common end time)
against wall time, log axes, Pareto front marked. Reference: the finest run (largest R,
smallest nu) unless a Richardson estimate is possible.
Usage: .venv/bin/python examples/plots/convergence.py
Writes docs/speed_accuracy.png and docs/data/speed_accuracy.csv."""
import csv
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rs = [r for r in csv.DictReader(open("docs/data/convergence.csv")) if not r["fault"]]
vol = {}
for r in csv.DictReader(open("docs/data/convergence_series.csv")):
    if abs(float(r["t"]) - 3.0) < 0.026:
        vol[r["case"]] = float(r["volume"])
col = "D_t3" if all(r["D_t3"] not in ("", "NaN") and float(r["t_end"]) >= 2.99 for r in rs) else "D_t2"
for r in rs:
    r["R"] = float(r["R"]); r["nu"] = float(r["nu"]); r["D"] = float(r[col]); r["wall"] = float(r["wall_s"])
# Reference: Richardson in R at the smallest nu, if three radii at that nu (order p from the three).
nu0 = min(r["nu"] for r in rs)
byR = sorted([r for r in rs if r["nu"] == nu0], key=lambda r: r["R"])
ref, how = None, "no Richardson estimate: D is not monotone in R at the smallest nu"
Ds = [r["D"] for r in byR]
monotone = len(Ds) >= 3 and (all(a < b for a, b in zip(Ds, Ds[1:])) or all(a > b for a, b in zip(Ds, Ds[1:])))
if monotone:
    # first order in 1/R (the IB interpolation kernel has fixed width in Δx)
    r1, r2 = byR[-2], byR[-1]
    h1, h2 = 1 / r1["R"], 1 / r2["R"]
    ref = (r2["D"] * h1 - r1["D"] * h2) / (h1 - h2)
    how = f"Richardson (first order in 1/R) from R={r1['R']:.0f},{r2['R']:.0f} at nu={nu0}"
finest = max(rs, key=lambda r: (r["R"], -r["nu"]))
with open("docs/data/speed_accuracy.csv", "w") as f:
    f.write(f"case,R,nu,D({col}),V_over_V0_t3,wall_s,err_vs_finest,err_vs_richardson\n")
    for r in rs:
        e1 = abs(r["D"] - finest["D"]) / finest["D"]
        e2 = abs(r["D"] - ref) / abs(ref) if ref else float("nan")
        r["e1"], r["e2"] = e1, e2
        f.write(f"{r['case']},{r['R']:.0f},{r['nu']},{r['D']:.5f},{vol.get(r['case'], float('nan')):.4f},{r['wall']:.1f},{e1:.4f},{e2:.4f}\n")
    f.write(f"# finest={finest['case']} D={finest['D']:.5f}; reference={ref}; {how}\n")
fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
for k, (key, title) in enumerate([("e1", f"error vs finest ({finest['case']})"), ("e2", "error vs Richardson estimate")]):
    pts = [r for r in rs if r[key] > 0 and np.isfinite(r[key])]
    for r in pts:
        ax[k].loglog(r["wall"], r[key], "o", color="C0" if r["nu"] == nu0 else "C1")
        ax[k].annotate(f"R{r['R']:.0f} ν{r['nu']}", (r["wall"], r[key]), fontsize=8)
    pts.sort(key=lambda r: r["wall"])
    front, best = [], float("inf")
    for r in pts:
        if r[key] < best:
            front.append(r); best = r[key]
    ax[k].loglog([r["wall"] for r in front], [r[key] for r in front], "k--", lw=1, label="Pareto front")
    ax[k].axhline(0.02, color="r", lw=0.7, label="2 %")
    ax[k].set(xlabel="wall time (s), 2 shared cores", ylabel=f"|ΔD|/D at {col[2:]}", title=title)
    ax[k].legend(fontsize=8)
fig.suptitle("G = 0.075, Re = 0.1: D_xz accuracy against cost")
fig.tight_layout()
fig.savefig("docs/speed_accuracy.png", dpi=110)
print(open("docs/data/speed_accuracy.csv").read())
