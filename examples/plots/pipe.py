"""Figs. 16-18 analogue: shapes (membrane cut by y = L_y/2) and centroid paths of a capsule in
square-pipe flow. Reads docs/data/pipe_series.csv, pipe_cuts.csv, pipe_summary.csv
(written by `cargo run --release --example pipe`); writes docs/pipe_shapes.png and
docs/pipe_centroid.png.
Usage: python examples/plots/pipe.py"""
import collections
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def rows(p):
    with open(p) as f:
        return list(csv.DictReader(f))


def duct_u(z, terms=40):
    """Undisturbed square-duct speed u(y = 0, z)/u_bar, z in [-1/2, 1/2] (side 1), series
    solution (White, Viscous Fluid Flow, Eq. 3-48)."""
    a = 0.5
    u = sum((-1) ** ((n - 1) // 2) * (1 - 1 / math.cosh(n * math.pi / 2)) * math.cos(n * math.pi * z / (2 * a)) / n**3
            for n in range(1, 2 * terms, 2)) * 16 * a * a / math.pi**3
    mean = a * a / 3 * (1 - 192 / math.pi**5 * sum(math.tanh(n * math.pi / 2) / n**5 for n in range(1, 2 * terms, 2)))
    return u / mean


series = collections.defaultdict(list)
for r in rows("docs/data/pipe_series.csv"):
    series[r["case"]].append({k: (float(v) if k not in ("case", "shape") else v) for k, v in r.items()})
summary = {r["case"]: r for r in rows("docs/data/pipe_summary.csv")}
cuts = collections.defaultdict(lambda: collections.defaultdict(list))
for r in rows("docs/data/pipe_cuts.csv"):
    cuts[r["case"]][float(r["t"])].append([float(r[k]) for k in ("x1", "z1", "x2", "z2")])
cases = [c for c in ["sphere_Z0", "biconcave_Z0", "sphere_Z0.25", "sphere_Zmax"] if c in series]
s0 = summary[cases[0]]
lx, ly, lz = (float(v) for v in s0["domain"].split("x"))
R = float(s0["R"])
title = (f"Capsule in square-pipe flow, R = {R:g} (D/H = {2 * R / lz:g}, level {s0['mesh_level']}, {s0['vertices']} vertices), "
         f"{s0['domain']}, Re = {float(s0['Re']):.2f}, G = μū/K¹ = {float(s0['G']):g}, C_a = 0.01, ν = {s0['nu']}")

# ---- shapes ----------------------------------------------------------------------------------
ncol = max(len(cuts[c]) for c in cases)
fig, ax = plt.subplots(len(cases), ncol, figsize=(2.6 * ncol, 2.2 * len(cases)), squeeze=False)
for i, c in enumerate(cases):
    s = summary[c]
    for j, t in enumerate(sorted(cuts[c])):
        a = ax[i][j]
        for x1, z1, x2, z2 in cuts[c][t]:
            a.plot([x1 / lz, x2 / lz], [z1 / lz, z2 / lz], "k-", lw=1.1)
        for zw in (0, 1):
            a.axhline(zw, color="0.4", lw=2)
        a.axhline(0.5, color="0.6", lw=0.5, ls=":")
        a.annotate("", xy=(0.45, 0.06), xytext=(0.25, 0.06), arrowprops=dict(arrowstyle="->", color="tab:blue"))
        a.set_xlim(-0.55, 0.55)
        a.set_ylim(-0.03, 1.03)
        a.set_aspect("equal")
        a.set_title(f"t* = {t:.2f}", fontsize=8)
        a.tick_params(labelsize=7)
        if j == 0:
            a.set_ylabel(f"{c}\nz/H", fontsize=8)
        if i == len(cases) - 1:
            a.set_xlabel("(x − x̄)/H", fontsize=8)
    for j in range(len(cuts[c]), ncol):
        ax[i][j].axis("off")
    if s["fault"]:
        ax[i][len(cuts[c]) - 1].set_title(f"t* = {max(cuts[c]):.2f} (watchdog stop)", fontsize=8, color="tab:red")
fig.suptitle(title + "\ncut y = L_y/2, flow to the right (arrow); walls at z = 0, H", fontsize=9)
fig.tight_layout()
fig.savefig("docs/pipe_shapes.png", dpi=110)

# ---- centroid, speed, shape measures ---------------------------------------------------------
fig, ax = plt.subplots(2, 2, figsize=(12, 8))
vax = ax[1][1].twinx()
for c in cases:
    rs = series[c]
    t = np.array([r["t"] for r in rs])
    # the last row of a stopped run can sit inside its failed interval: its time is steps/steps_per_t
    z = np.array([r["Z"] for r in rs])
    x = np.array([r["xc_lat"] for r in rs])
    ubar = float(summary[c]["u_bar"])
    spt = float(summary[c]["steps_per_t"])
    st = np.array([r["steps"] for r in rs])
    lab = c + (" (stopped)" if summary[c]["fault"] else "")
    if float(rs[0]["Z0"]) > 0:
        ax[0][0].plot(t, (z - z[0]) * 1e3, label=f"{lab}, Z0 = {z[0]:.3f}")
    # body speed from the centroid's x (central differences), over u_bar
    if len(t) > 2:
        U = np.gradient(x, st) / ubar
        line, = ax[0][1].plot(t[1:], U[1:], label=lab)
        uf = np.array([duct_u((zz * lz / 2) / lz) for zz in z])
        ax[0][1].plot(t, uf, ":", color=line.get_color(), lw=1)
    ax[1][0].plot(t, [r["rear_dimple"] for r in rs], label=lab)
    ax[1][1].plot(t, [r["area"] for r in rs], label=f"{lab}")
    vax.plot(t, [1e3 * r["volume_added"] for r in rs], "--", color=ax[1][1].lines[-1].get_color(), lw=1)
ax[0][0].set(xlabel="t* = tū/D", ylabel="(Z − Z0) × 10³,  Z = (z_c − H/2)/(H/2)",
             title="off-centre release: lateral drift (< 0: toward the axis)")
ax[0][0].axhline(0, color="0.6", lw=0.6)
ax[0][0].legend(fontsize=8)
ax[0][1].set(xlabel="t*", ylabel="U/ū", title="body speed dx_c/dt (solid); undisturbed duct u(z_c) (dotted)")
ax[0][1].legend(fontsize=8)
ax[1][0].set(xlabel="t*", ylabel="(x_rear-axis vertex − x_min)/R",
             title="rear concavity (parachute: > 0; axial cases only meaningful)")
ax[1][0].legend(fontsize=8)
ax[1][1].set(xlabel="t*", ylabel="A/A0 (solid)", title="area A/A0 (solid), volume_added (dashed, right)")
vax.set_ylabel("volume_added × 10³ (of V0)")
ax[1][1].legend(fontsize=8)
fig.suptitle(title, fontsize=9)
fig.tight_layout()
fig.savefig("docs/pipe_centroid.png", dpi=110)
print("wrote docs/pipe_shapes.png docs/pipe_centroid.png")
