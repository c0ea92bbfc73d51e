#!/bin/sh
# The workbench's Must-show case table (issue 14): truth logs (tests/truth.c: its own
# time-step train, 12 masses, its own driver, 1 Hz, speed noise 0.4 km/h) on real TTOBench
# geometry (tests/lines/tto-*, made by `ecodrive import ttobench`) and on tests/lines/wb-line,
# with hidden effects, two at once, a harsh driver, the three recorder defects and a curve
# law none of the model's formulas is.  Per case: diagnose's verdict and data warnings, then
# calibrate (the loop: verdicts, joint fits) on that log: fitted parameters against the truth,
# speed RMSE before -> after, the log's noise floor, the running-time error after; and the null
# cases over SEEDS noise seeds on every track (verdict none expected on each).
#
#   sh bench/wb_cases.sh [SEEDS]          (default 10; release build: build/rel)
#
# Slow-ish (≈ 1-2 min at 10 seeds on one core); `make test` runs a fast subset
# (tests/wb_cases.sh and test_workbench.c).
set -e
exec env PYTHONPATH=bench python3 - "${REL:-build/rel}" "${1:-10}" <<'EOF'
import sys
from wb_truth import SEEDS, T, S, run, truth_log
TR = {"SG": "tto-stgallen-wil", "VK": "tto-vasteras-kolback", "FB": "tto-fribourg-bern",
      "YZ": "tto-yizhuang", "WB": "wb-line"}
LD = {k: "tests/lines/" + v for k, v in TR.items()}
# Västerås–Kolbäck is straight; with its compass heading (WSW, 250 deg) a wind there is testable,
# and indistinguishable from a change of Davis A and B
import shutil
shutil.copytree(LD["VK"], T + "/vk-heading")
open(T + "/vk-heading/heading.csv", "w").write("km,heading_deg\n0,250\n")
TR["VH"], LD["VH"] = "tto-vasteras-kolback + heading 250", T + "/vk-heading"

def log(track, case, seed, opts="-"):
    return truth_log(LD[track], case, seed, "%s-%s-%s-%d.csv" % (track, case.replace("+", "_"), opts.replace(",", "_"), seed), opts)

def model(track):
    return ["--line", LD[track], "--stock", S]

# the truth of each hidden case, in the the docs/formats.md keys (tests/truth.c truth_case)
TRUTH = {"none": "-", "curve": "curve rockl x 1", "tunnel": "tunnel factor 2", "wind": "wind 30 km/h from 45 deg",
         "mass": "mass 160 t (stock 135)", "traction": "traction share 0.75",
         "davis": "davis A,B,C x 1.3 (2.41->3.13 kN, 0.0247->0.0321, 0.00057->0.000741)",
         "starting": "starting min 10 kg/t", "adhesion": "adhesion mu 0.09",
         "curvelaw": "curve 0.6*(1000/R)^1.5 kg/t (no model formula)"}
DEFECT = {"tacho": "speed channel 2 % high", "odometer": "odometer 2 % short", "lag": "notch channel 3 s late"}

def truth_text(case, opts):
    t = " + ".join(TRUTH[c] for c in case.split("+"))
    for o in opts.split(","):
        if o in DEFECT:
            t = (t + "; " if t != "-" else "") + DEFECT[o]
        if o == "harsh":
            t += " [harsh driver]"
    return t

def fmt_params(eff):
    out = []
    for name, p in eff.items():
        if name == "wind" and "from_deg" in p:
            p = {"speed_kmh": p["speed_kmh"], "from_deg": p["from_deg"]}
        out.append(name + " " + ",".join("%s:%.4g" % (k, v) if isinstance(v, float) else "%s:%s" % (k, v)
                                        for k, v in p.items()))
    return "; ".join(out) if out else "-"

rows = []
def case(track, name, opts="-", seed=1):
    p = log(track, name, seed, opts)
    d = run("diagnose", p, *model(track), "--json")
    c = run("calibrate", p, *model(track), "--out", "%s/cal-%d/592" % (T, len(rows)), "--json")
    eff = dict(c["effects"])
    for pl in c["per_log"]:
        if "wind" in pl and any("wind" in s["all_params"] for s in c["steps"]):
            eff["wind"] = pl["wind"]
    f = "-"
    if d["verdict"] != "none":  # fit of diagnose's verdict alone (what the user would run next)
        fj = run("fit", p, *model(track), "--effect", d["verdict"], "--json")
        f = fmt_params({d["verdict"]: fj["params"]}) + (" {" + ",".join(sorted({w["kind"] for w in fj["warnings"]})) + "}"
                                                        if fj["warnings"] else "")
    warn = ",".join(w["kind"] + ("=%+.3g" % w["value"]) for w in d["data_warnings"])
    steps = " > ".join(s["verdict"] + ("(%s)" % s["how"][0] if s["how"] != "diagnose" else "") for s in c["steps"])
    fw = sorted({w["kind"] for s in c["steps"] for w in s.get("warnings", [])})
    for rj in c.get("rejected", []):  # a verdict whose joint fit gained nothing, and why
        steps += " > not %s {%s}" % (rj["verdict"], ",".join(sorted({w["kind"] for w in rj["warnings"]})))
    rows.append((TR[track], truth_text(name, opts), d["verdict"] + (" [" + warn + "]" if warn else ""), f,
                 (steps or "-") + (" {" + ",".join(fw) + "}" if fw else ""), fmt_params(eff),
                 "%.2f -> %.2f" % (c["before"]["speed_rmse_kmh"], c["after"]["speed_rmse_kmh"]),
                 "%.2f" % c["floor_kmh"], "%.2f" % c["floor_ratio"], "%+.2f %%" % c["after"]["time_error_pct"],
                 c["stopped_at"]))
    return d, c

# one hidden effect on real geometry
case("SG", "curve"); case("SG", "mass"); case("FB", "mass"); case("VK", "traction"); case("SG", "davis")
case("SG", "wind"); case("WB", "wind"); case("SG", "curvelaw"); case("WB", "curvelaw")
# a very different driver: notch 6 or nothing, late hard braking, a signal stop every ~3 km
case("SG", "none", "harsh"); case("SG", "starting", "harsh"); case("SG", "adhesion", "harsh")
case("YZ", "adhesion"); case("YZ", "mass", "harsh")
# two hidden effects at once: separable, and not separable on one log
case("WB", "tunnel+mass"); case("SG", "curve+mass"); case("VK", "mass+traction")
case("VH", "davis+wind"); case("YZ", "starting+adhesion")
# the recorder's defects: data warnings, not physics
for tr in ("WB", "SG"):
    for df in ("tacho", "odometer", "lag"):
        case(tr, "none", df)

hdr = ("track", "truth (hidden)", "diagnose verdict [data warnings]", "fit of the verdict {warnings}",
       "calibrate steps ((s) screened) {warnings}", "calibrated", "RMSE km/h", "floor", "x floor", "time after", "stopped at")
print("| " + " | ".join(hdr) + " |")
print("|" + "---|" * len(hdr))
for r in rows:
    print("| " + " | ".join(r) + " |")

# null cases: verdict none on every seed, every track, both drivers
print()
print("| null case (no hidden effect) | seeds | verdict none | other verdicts | data warnings | x floor (median) |")
print("|---|---|---|---|---|---|")
bad = 0
for tr, opts in (("SG", "-"), ("VK", "-"), ("FB", "-"), ("YZ", "-"), ("WB", "-"), ("SG", "harsh"), ("YZ", "harsh")):
    none, other, nw, ratios = 0, {}, 0, []
    for sd in range(1, SEEDS + 1):
        d = run("diagnose", log(tr, "none", sd, opts), *model(tr), "--json")
        none += d["verdict"] == "none"
        if d["verdict"] != "none":
            other[d["verdict"]] = other.get(d["verdict"], 0) + 1
        nw += len(d["data_warnings"])
        ratios.append(d["floor_ratio"])
    bad += none != SEEDS
    ratios.sort()
    print("| %s%s | %d | %d | %s | %d | %.2f |" % (TR[tr], " [harsh driver]" if opts == "harsh" else "", SEEDS, none,
          ", ".join("%s %d" % kv for kv in other.items()) or "-", nw, ratios[len(ratios) // 2]))
sys.exit(1 if bad else 0)
EOF
