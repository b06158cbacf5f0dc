#!/usr/bin/env python3
"""Fit the first-order lag model of the roll damping to a damping sweep.

    Cr_thetadot(w) = d + e / (1 + (w tau)^2)

d: the quasi-steady (high-frequency) damping; e / (1 + (w tau)^2): a lagged
contribution that fades above the flow's relaxation rate 1 / tau.  With d < 0 < e
the damping changes sign at the neutral frequency w0 = sqrt(e / -d - 1) / tau.
For each value of the second varied key (or the whole table with one key) prints
tau, 1 / tau, d, e, the fit's RMS and w0.  tau by a scan, d and e by linear least
squares.  Standard library only.

    python3 docs/scripts/lag_model.py runs/sweep_damping_map/sweep.csv
"""
import csv
import math
import sys


def fit(points):
    best = None
    for k in range(1, 400):
        tau = 0.01 * k
        b = [1.0 / (1.0 + (w * tau) ** 2) for w, _ in points]
        y = [c for _, c in points]
        n = len(points)
        s12, s22 = sum(b), sum(v * v for v in b)
        t1, t2 = sum(y), sum(v * yy for v, yy in zip(b, y))
        det = n * s22 - s12 * s12
        if det == 0.0:
            continue
        d = (t1 * s22 - t2 * s12) / det
        e = (n * t2 - s12 * t1) / det
        res = sum((d + e * v - yy) ** 2 for v, yy in zip(b, y))
        if best is None or res < best[0]:
            best = (res, tau, d, e)
    res, tau, d, e = best
    w0 = math.sqrt(e / -d - 1.0) / tau if d < 0.0 < e and e > -d else float("nan")
    return tau, d, e, math.sqrt(res / len(points)), w0


def main(path, x="motion.frequency", y="Cr_thetadot"):
    rows = [r for r in csv.DictReader(open(path)) if r.get(y)]
    keys = [k for k in rows[0] if k not in ("run", "status", "case", x) and "." in k]
    group = keys[0] if keys else None
    groups = sorted({r[group] for r in rows}, key=float) if group else [None]
    print(f"{group or 'all':>16} {'tau':>6} {'1/tau':>6} {'d':>8} {'e':>8} {'rms':>7} {'w0':>6}")
    for g in groups:
        pts = [(float(r[x]), float(r[y])) for r in rows if g is None or r[group] == g]
        if len(pts) < 4:
            continue
        tau, d, e, rms, w0 = fit(pts)
        print(f"{g or 'all':>16} {tau:6.2f} {1 / tau:6.2f} {d:8.4f} {e:8.4f} {rms:7.4f} {w0:6.2f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: lag_model.py SWEEP.csv")
    main(sys.argv[1])
