#!/bin/sh
# The workbench on fuel and on effects outside the first library (issue 24's Must-show table):
# truth logs (tests/truth.c: its own time-step train, 12 masses, its own driver, 1 Hz, speed noise
# 0.4 km/h, fuel counter 0.001 l) on a line that climbs high (valencia-cuenca, 7-1140 m) and on
# real TTOBench geometry (tests/lines/tto-yizhuang, tto-stgallen-wil).  Per case: diagnose's
# verdict with the case's own effect left out of the library (`--exclude`: the library as it was
# before that effect was written), where it says the model fails; then diagnose with the whole
# library, the fit of its verdict (the stretch pinned for lowadh, the notch range for fuelscale),
# speed RMSE and fuel error (replay; fuel model at the measured states) before -> after, and the
# floors.  The null case over SEEDS seeds on every line (verdict none expected on each).
#
#   sh bench/wb_fuel_cases.sh [SEEDS]      (default 10; release build: build/rel)
set -e
exec env PYTHONPATH=bench python3 - "${REL:-build/rel}" "${1:-10}" <<'PY'
from wb_truth import SEEDS, T, S, run, truth_log
LINES = {"VC": "lines/valencia-cuenca", "YZ": "tests/lines/tto-yizhuang", "SG": "tests/lines/tto-stgallen-wil"}
TRUTH = {"none": "-", "fuel": "fuel x 1.065 at notches 4-6 (injector wear)", "aux": "aux 40 kW hotel load",
         "derate": "derate 4 %/100 m above 600 m", "lowadh": "mu 0.06 on the 2 km after the first stop",
         "mass+fuel": "mass 160 t + fuel x 1.065 at notches 4-6",
         "localres": "4 kg/t extra resistance on 3 km from 40 % of the line"}
# the effect each case hides, left out of the library for the 'before' diagnose
OWN = {"fuel": "fuelscale", "aux": "aux", "derate": "derate", "lowadh": "lowadh", "localres": "localres"}

def log(track, case, seed):
    return truth_log(LINES[track], case, seed, "%s-%s-%d.csv" % (track, case.replace("+", "_"), seed))

def model(track, stock=S):
    return ["--line", LINES[track], "--stock", stock]

def first_stop_km(track):
    import csv
    rows = [r for r in csv.reader(open(LINES[track] + "/stations.csv")) if r and not r[0].startswith("#")][1:]
    km = [float(r[0]) for r in rows[1:-1] if r[4].strip() == "yes"]
    return km[0] if km else None

def where(d):
    if d["verdict"] == "unexplained":
        w = d["where"]
        c = w["correlates"][0] if w["correlates"] else None
        s = w["summary"] or "-"
        if d.get("fuel", {}).get("mismatch"):
            s += "; fuel: " + d["fuel"]["where"]
        return s + ("; follows %s r %+.2f" % (c["variable"], c["r"]) if c else "")
    if d.get("fuel", {}).get("mismatch"):
        return "fuel: " + d["fuel"]["where"]
    return "-"

rows = []
for track in ("VC", "YZ", "SG"):
    for case in ("fuel", "aux", "derate", "lowadh", "localres", "mass+fuel"):
        if case == "lowadh" and first_stop_km(track) is None:
            continue
        if case == "derate" and track == "YZ":
            continue  # Yizhuang never climbs above 21 m: a derate from 600 m does nothing there
        p = log(track, case, 1)
        own = OWN.get(case)
        before = run("diagnose", p, *model(track), "--json", *(["--exclude", own] if own else []))
        d = run("diagnose", p, *model(track), "--json")
        v = d["verdict"]
        fx = None
        if case in ("lowadh", "localres") and v == "unexplained":
            v = case  # what a user writes for a stretch where the effort falls short: the stretch
                          # from where's km bin, started at the station there (the first stop)
        if v not in ("none", "unexplained"):
            arg = v
            if v == "lowadh":
                a = first_stop_km(track)
                arg = "lowadh=from_km:%g,to_km:%g" % (a, a + 2)
            if v == "localres":
                import math
                a = math.floor(0.4 * float(open(LINES[track] + "/line.ini").read().split("length_km")[1].split("=")[1].split()[0]))
                arg = "localres=from_km:%g,to_km:%g" % (a, a + 3)
            if v == "fuelscale":
                arg = "fuelscale=from_notch:4,to_notch:6"
            fx = run("fit", p, *model(track), "--effect", arg, "--json", ok=(0,))
        # a second step when the first was motion and the fuel is still off (library + fuel)
        step2 = ""
        after = fx["after"] if fx else None
        if fx and case == "mass+fuel":
            ini = "%s/%s-%s.ini" % (T, track, case)
            f2 = run("fit", p, *model(track), "--effect", "mass", "--write", "%s/st-%s/592" % (T, track), "--json")
            d2 = run("diagnose", p, *model(track, "%s/st-%s/592" % (T, track)), "--json")
            step2 = d2["verdict"]
            if step2 == "fuelscale":
                f3 = run("fit", p, *model(track, "%s/st-%s/592" % (T, track)), "--effect",
                         "fuelscale=from_notch:4,to_notch:6", "--json")
                after = f3["after"]
                step2 += " (scale %.4f)" % f3["params"]["scale"]
        b = d.get("fuel", {})
        rows.append((LINES[track].split("/")[-1], TRUTH[case], before["verdict"], where(before),
                     (v if d["verdict"] == v else d["verdict"] + " (fitted: " + v + " on that stretch)") +
                     (" -> " + step2 if step2 else ""),
                     ", ".join("%s:%.4g" % (k, x) for k, x in (fx["params"] if fx else {}).items() if isinstance(x, float)) or "-",
                     d["speed_rmse_kmh"], after["speed_rmse_kmh"] if after else float("nan"), d["floor_kmh"],
                     b.get("error_pct", float("nan")), after["fuel_error_pct"] if after else float("nan"),
                     b.get("floor_pct", float("nan"))))
print("| line | truth | verdict (own effect left out) | where it says it fails | verdict (whole library) | fitted | speed RMSE before -> after (km/h) | floor | fuel error (model at measured states) | replay fuel after | fuel floor |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print("| %s | %s | %s | %s | %s | %s | %.3f -> %.3f (%.2f x) | %.3f | %+.2f %% | %+.3f %% | %.2f %% |" % (
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[7] / r[8], r[8], r[9], r[10], r[11]))
print()
print("null (no hidden effect), %d seeds per line:" % SEEDS)
for track in ("VC", "YZ", "SG"):
    verdicts = []
    worst = 0.0
    for seed in range(1, SEEDS + 1):
        p = log(track, "none", seed)
        d = run("diagnose", p, *model(track), "--json")
        verdicts.append(d["verdict"])
        worst = max(worst, abs(d["fuel"]["error_pct"]) / d["fuel"]["floor_pct"])
    print("  %-22s %s   (fuel: the largest |error| / floor %.2f)" % (LINES[track].split("/")[-1],
          " ".join(verdicts), worst))
PY
