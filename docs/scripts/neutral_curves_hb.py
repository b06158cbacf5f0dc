"""The neutral curves (Cr_thetadot = 0, linear interpolation between the map's
frequencies) of four roll-damping maps (docs/validation.md section 32): the shipped
march (docs/figures/damping_map.csv), the march converged over 12 cycles
(damping_map_converged.csv), harmonic balance free at K = 1 (damping_map_hb.csv) and the
shipped harmonic-balance map, held half-wave symmetric (damping_map_hb_symmetric.csv).  Writes
docs/figures/neutral_curves_hb.csv for docs/scripts/neutral_curves_hb.gp.
    /usr/bin/python3 docs/scripts/neutral_curves_hb.py && gnuplot docs/scripts/neutral_curves_hb.gp
"""
import csv

MAPS = [("march_shipped", "docs/figures/damping_map.csv"),
        ("march_converged", "docs/figures/damping_map_converged.csv"),
        ("harmonic_balance", "docs/figures/damping_map_hb.csv"),
        ("harmonic_balance_symmetric", "docs/figures/damping_map_hb_symmetric.csv")]


def load(path):
    d = {}
    for r in csv.DictReader(open(path)):
        if r["status"] == "ok":
            d[(float(r["flow.alpha_deg"]), float(r["motion.frequency"]))] = float(r["Cr_thetadot"])
    return d


def neutral(d, alpha):
    ws = sorted(w for (a, w) in d if a == alpha)
    for w0, w1 in zip(ws, ws[1:]):
        c0, c1 = d[(alpha, w0)], d[(alpha, w1)]
        if c0 > 0 >= c1:
            return w0 + (w1 - w0) * c0 / (c0 - c1)
    return None


maps = [(name, load(path)) for name, path in MAPS]
alphas = sorted({a for _, d in maps for (a, _) in d})
with open("docs/figures/neutral_curves_hb.csv", "w") as out:
    out.write("alpha_deg," + ",".join(name for name, _ in maps) + "\n")
    for a in alphas:
        values = [neutral(d, a) for _, d in maps]
        if all(v is None for v in values):
            continue
        out.write("%g," % a + ",".join("" if v is None else "%.4f" % v for v in values) + "\n")
print(open("docs/figures/neutral_curves_hb.csv").read(), end="")
