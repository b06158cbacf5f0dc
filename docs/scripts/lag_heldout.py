# Held-out check of a lag model (docs/validation.md section 28): its small-amplitude
# forced-roll derivatives against the CFD runs of a sweep table it was not fitted to.
#   python3 docs/scripts/lag_heldout.py FIT_DIR SWEEP.csv run-0002,run-0004,...
import json, sys, math, csv
m = json.load(open(sys.argv[1] + "/model.json"))
a1, a2 = m["coefficients"]["a1"], m["coefficients"]["a2"]
tau = m["lag"]["tau"]; b1 = m["lag"]["b"][m["lag"]["k"].index(1)]; mm = m["added_inertia"]
rows = list(csv.DictReader(open(sys.argv[2])))
held = [r for r in rows if r["status"] == "ok" and r["run"] in sys.argv[3].split(",")]
e1 = e2 = 0.0
for r in held:
    w = float(r["motion.frequency"]); H = a1 + 1j * w * a2 - mm * w * w + b1 / (1 + 1j * w * tau)
    d1 = H.real - float(r["Cr_theta"]); d2 = H.imag / w - float(r["Cr_thetadot"])
    e1 += d1 * d1; e2 += d2 * d2
    print("held out w %.1f A %s: Cr_theta CFD %+.4f model %+.4f | Cr_thetadot CFD %+.4f model %+.4f" % (w, r["motion.amplitude_deg"], float(r["Cr_theta"]), H.real, float(r["Cr_thetadot"]), H.imag / w))
print("RMS held out (%d runs): Cr_theta %.4f, Cr_thetadot %.4f" % (len(held), math.sqrt(e1 / len(held)), math.sqrt(e2 / len(held))))
s = json.load(open(sys.argv[1] + "/summary.json")); print("linear", s["linear"], "tau", tau, "m", mm, "rms", s["rms"])
