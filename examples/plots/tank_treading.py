"""Fig. 12 analogue: marker z − z_c (and x − x_c) against t*, and the tank-treading period
from the marker's mean angular rate about the centroid in the x–z plane.
Usage: .venv/bin/python examples/plots/tank_treading.py
Writes docs/tank_treading.png and docs/data/tank_treading_period.csv."""
import csv, math
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rs = list(csv.DictReader(open("docs/data/tank_treading.csv")))
t = np.array([float(r["t"]) for r in rs])
dx = np.array([float(r["marker_dx"]) for r in rs])
dz = np.array([float(r["marker_dz"]) for r in rs])
th = np.unwrap(np.arctan2(dz, dx))
# Fit the phase after the start-up transient (t* > 2): theta = a + w t.
m = t > 2.0
w, a = np.polyfit(t[m], th[m], 1)
period = 2 * math.pi / abs(w)
# Zero crossings of dz, for comparison (half-period spacing).
zc = [t[i] - dz[i] * (t[i + 1] - t[i]) / (dz[i + 1] - dz[i]) for i in range(len(t) - 1) if dz[i] * dz[i + 1] < 0 and t[i] > 1.0]
half = np.diff(zc) if len(zc) > 1 else []
period_zc = 2 * float(np.mean(half)) if len(half) else float("nan")
# Interior extrema of x − x_c and z − z_c (a max and the next min are half a period apart).
def extrema(y):
    return [t[i] for i in range(1, len(t) - 1) if t[i] > 1.0 and (y[i] - y[i - 1]) * (y[i + 1] - y[i]) < 0]
ex = sorted(extrema(dx) + extrema(dz))
ext_x, ext_z = extrema(dx), extrema(dz)
halves = list(np.diff(ext_x)) + list(np.diff(ext_z))
period_ext = 2 * float(np.mean(halves)) if halves else float("nan")
with open("docs/data/tank_treading_period.csv", "w") as f:
    f.write("method,period_tstar,fit_window,n_zero_crossings,turned_rad\n")
    f.write(f"phase_fit,{period:.3f},t*>2 to {t[-1]:.2f},{len(zc)},{th[m][-1]-th[m][0]:.3f}\n")
    f.write(f"zero_crossings,{period_zc:.3f},t*>1,{len(zc)},\n")
    f.write(f"extrema,{period_ext:.3f},x extrema {[round(float(v),2) for v in ext_x]} z extrema {[round(float(v),2) for v in ext_z]},,\n")
fig, ax = plt.subplots(1, 2, figsize=(11, 4))
ax[0].plot(t, dz, label="z − z_c")
ax[0].plot(t, dx, label="x − x_c", alpha=0.6)
ax[0].set(xlabel="t* = tΓ", ylabel="marker − centroid (Δx)", title=f"G = 0.075, Re = {rs[0]['case'].split('Re')[-1]}, R = 6")
ax[0].legend()
ax[1].plot(t, th - th[0])
ax[1].plot(t[m], a + w * t[m] - th[0], "k--", lw=0.8, label=f"fit: period = {period:.1f} t*")
ax[1].set(xlabel="t*", ylabel="marker angle about centroid (rad)", title="tank-treading phase (paper: period ≈ 17 t*)")
ax[1].legend()
fig.tight_layout()
fig.savefig("docs/tank_treading.png", dpi=110)
print(open("docs/data/tank_treading_period.csv").read())
