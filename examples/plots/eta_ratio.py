"""Where the viscosity ratio's effect on the small-deformation D comes from: D(η)/D(η = 1) of a
neo-Hookean capsule at Ca_Gs = 0.01 (fluid B marked by the membrane), against the resolution
t* at R = 6, 9 and 12 (walls at ±4R, the box scaled with R), as the ratio of the two runs at
the same t*; and against η at R = 6 for two ν, with the variants that left it unchanged (walls at ±10R,
Peskin's 4-point kernel, mesh level 4, Re = 0.025, Ca_Gs = 0.0025). Barthès-Biesel & Rallison
have the ratio 1 at small Ca for any η.
Data: docs/data/interior.csv (examples/evidence/viscosity_ratio.rs).
Usage: python examples/plots/eta_ratio.py. Writes docs/eta_ratio.png."""
import csv
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = [r for r in csv.DictReader(open("docs/data/interior.csv")) if r["marker"] == "membrane"]


def d(eta, ca="0.01", nu="0.08", re="0.1", radius="6", tag=""):
    """D_mean of the case with these parameters and extra-key tag ("" for none)."""
    name = f"eta{eta}_Ca{ca}_nu{nu}_Re{re}_R{radius}_membrane" + (f"_{tag}" if tag else "")
    hits = [float(r["D_mean"]) for r in rows if r["case"] == name]
    return hits[-1] if hits else None


fig, (ar, ae) = plt.subplots(1, 2, figsize=(12, 4.8))
# Against t* at R = 6, 9, 12, walls at ±4R: the ratio at equal times.
series = {}
for r in csv.DictReader(open("docs/data/interior_series.csv")):
    series.setdefault(r["case"], {})[round(float(r["t"]), 2)] = float(r["d_xz"])
for radius, dom, color in [("6", "48x24x48", "tab:orange"), ("9", "72x36x72", "tab:red"), ("12", "96x48x96", "darkred")]:
    one = series.get(f"eta1_Ca0.01_nu0.08_Re0.1_R{radius}_membrane_domain{dom}", {})
    five = series.get(f"eta5_Ca0.01_nu0.08_Re0.1_R{radius}_membrane_domain{dom}", {})
    ts = sorted(t for t in one if t in five and t >= 0.5)
    if ts:
        ar.plot(ts, [five[t] / one[t] for t in ts], color=color, label=f"R = {radius}")
ar.axhline(1.0, color="gray", lw=0.8)
ar.set_xlabel("t* = Γt")
ar.set_ylabel("D(η = 5) / D(η = 1) at the same t*")
ar.set_title("Ca_Gs = 0.01, ν = 0.08, walls at ±4R: against R")
ar.legend(fontsize=8)
# Against η at R = 6, default box.
for nu, etas, color in [("0.08", ["1", "2", "3", "5"], "black"), ("0.04", ["1", "2.5", "5", "10"], "tab:blue")]:
    e = [float(x) for x in etas if d(x, nu=nu)]
    r = [d(x, nu=nu) / d(1, nu=nu) for x in etas if d(x, nu=nu)]
    ae.plot(e, r, "o-", color=color, label=f"R = 6, ν = {nu}, walls at ±5R")
variants = [("walls ±10R", dict(tag="domain60x30x120")), ("peskin4", dict(tag="ibkernelpeskin4")),
            ("mesh level 4", dict(tag="meshlevel4")), ("Re = 0.025", dict(re="0.025")),
            ("Ca_Gs = 0.0025", dict(ca="0.0025"))]
for i, (label, kw) in enumerate(variants):
    if d(5, **kw) and d(1, **kw):
        ae.plot([5 + 0.12 * (i + 1)], [d(5, **kw) / d(1, **kw)], "s", ms=5, label=f"η = 5, {label}")
ae.axhline(1.0, color="gray", lw=0.8)
ae.set_xlabel("η")
ae.set_ylabel("D(η) / D(η = 1)")
ae.set_title("against η (R = 6), and variants at η = 5")
ae.legend(fontsize=7)
fig.tight_layout()
fig.savefig("docs/eta_ratio.png", dpi=110)
print("wrote docs/eta_ratio.png")
