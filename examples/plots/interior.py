"""A neo-Hookean capsule in shear at η = 1 and 5 with fluid B marked by the membrane
(`interior_marker` "membrane") at R = 6, 9 and 12, and by the phase field at R = 6: D_xz,
the inclination and ω/Γ against t*, and μ at the capsule's centre, with Barthès-Biesel &
Rallison's small-Ca D = (25/12) Ca_Gs (independent of η) and a sphere's ω/Γ = 1/2.
Data: docs/data/interior_series.csv (examples/evidence/viscosity_ratio.rs).
Usage: python examples/plots/interior.py. Writes docs/interior.png."""
import csv
import re
from collections import defaultdict
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

series = defaultdict(list)
for r in csv.DictReader(open("docs/data/interior_series.csv")):
    series[r["case"]].append(r)


def field(case, key):
    return re.search(f"_{key}([0-9.]+)(_|$)", case).group(1)


colors = {"1": "black", "5": "tab:red", "10": "tab:blue"}
widths = {"6": 0.9, "9": 1.6, "12": 2.4}
fig, axes = plt.subplots(2, 2, figsize=(13, 9))
(ad, ai), (aw, am) = axes
for case, rows in sorted(series.items()):
    eta, radius, ca, marker = rows[0]["eta"], field(case, "R"), float(field(case, "Ca")), rows[0]["marker"]
    if ca != 0.0375:
        continue
    t = [float(r["t"]) for r in rows]
    walls = "±4R" if "domain" in case else "±5R"
    style = ":" if marker != "membrane" else ("-" if walls == "±4R" else "--")
    kw = dict(color=colors.get(eta, "gray"), lw=widths.get(radius, 1.0), ls=style,
              label=f"η = {eta}, R = {radius}, walls {walls}, ν = {field(case, 'nu')}, {marker}")
    ad.plot(t, [float(r["d_xz"]) for r in rows], **kw)
    ai.plot(t, [float(r["inclination"]) / 3.141592653589793 for r in rows], **kw)
    aw.plot(t, [float(r["omega_over_gamma"]) for r in rows], **kw)
    am.plot(t, [float(r["mu_centre"]) for r in rows], **kw)
ad.axhline(25 / 12 * 0.0375, color="gray", ls="--", lw=0.8, label="BB&R (25/12) Ca_Gs, any η")
aw.axhline(0.5, color="gray", ls="--", lw=0.8, label="sphere: 1/2")
for a, y in [(ad, "D_xz"), (ai, "inclination / π"), (aw, "ω/Γ"), (am, "μ at the capsule's centre")]:
    a.set_xlabel("t*")
    a.set_ylabel(y)
    a.grid(alpha=0.3)
ad.set_ylim(0.0, 0.1)
aw.set_ylim(0.44, 0.51)
ai.set_ylim(0.15, 0.26)
ad.legend(fontsize=8)
am.legend(fontsize=8)
fig.suptitle("Neo-Hookean capsule, Ca_Gs = 0.0375, Re = 0.1: fluid B marked by the membrane and by φ")
fig.tight_layout()
fig.savefig("docs/interior.png", dpi=110)
print("wrote docs/interior.png")
