#!/usr/bin/env python3
"""stock592.py - rebuild stock/592/traction.csv from Salvador Zuriaga 2016's evidence, refit Davis to Fig. 3, and
print the tank-to-wheel efficiency of every notch by speed band (stock/592/README.md).

    python3 tools/stock592.py traction > stock/592/traction.csv
    python3 tools/stock592.py davis                     # the fit to Salvador Zuriaga 2016 Fig. 3, residuals
    python3 tools/stock592.py efficiency [traction.csv] # the table (default: the rule itself)

The rule (stock/592/README.md, "traction.csv"):
    wheel power in notch n, gear g:  P = min(P_env(v), eta_W * (Q_g,n(v) - Q_g,0) * engines * LHV)
    effort:                          F = min(F_start,n, P / v)
  P_env(v)   the converter's full-notch envelope, fitted to Salvador Zuriaga 2016 Fig. 3's notch-6 rows:
             745 kW * (1 - 0.84 (1 - v/80)^2) below 80 km/h, 745 kW above;
  eta_W      one Willans efficiency (wheel power per fuel above idle), 0.384, for every notch and gear;
  Q          Salvador Zuriaga 2016 Tables 2 and 3 (fuel.csv), per engine; Q_g,0 the idle flow of the gear;
  F_start,n  103 kN (Salvador Zuriaga 2016 Fig. 3, notch 3 at rest) scaled by (rpm_n / 1350)^2 below notch 3.
Only the standard library is used.
"""
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FIG3 = os.path.join(HERE, "..", "..", "shared", "data", "paper-003", "fig3.csv")

LHV_MJ_PER_L = 35.8          # diesel, lower heating value per litre (issue 11; 42.6 MJ/kg x 0.84 kg/l)
ENGINES = 4
ETA_W = 0.384                # wheel power / (fuel - idle fuel), every notch and gear
P_ENV_KW = 745.0             # converter envelope plateau (Salvador Zuriaga 2016 Fig. 3, notch 6, 75-83 km/h)
F_START_KN = 103.0           # Salvador Zuriaga 2016 Fig. 3 row km 0: notch 3 (1350 rpm) at rest
GEAR2_KMH = 90.0
RPM1 = [750, 870, 1130, 1350, 1600, 1850, 1950]          # Salvador Zuriaga 2016 Table 2
Q1 = [1.3, 4.2, 10.0, 18.0, 26.2, 39.7, 60.6]             # l/h per engine, Table 2
Q2 = [1.33, 10.0, 18.0, 29.0, 35.0, 46.0, None]           # Table 3 (notch 6: 0.0287 rpm + 6.4911)
SPEEDS = [0, 2.5, 5, 7.5, 10, 12.5, 15, 17.5, 20] + list(range(25, 90, 5)) + [89.9] + list(range(90, 145, 5))


def fuel_lph(gear, n, v_kmh):
    """Fuel flow per engine, l/h (fuel.csv)."""
    if gear == 1:
        return Q1[n]
    if n == 6:
        return 0.0287 * (11.7 * v_kmh + 378.0) + 6.4911
    return Q2[n]


def gear_at(v_kmh):
    return 2 if v_kmh >= GEAR2_KMH else 1


def p_env_kw(v_kmh):
    return P_ENV_KW * (1.0 - 0.84 * (1.0 - v_kmh / 80.0) ** 2) if v_kmh < 80 else P_ENV_KW


def kw_per_lph():
    return LHV_MJ_PER_L * 1000.0 / 3600.0   # kW carried by 1 l/h of diesel


def rule_effort_kn(n, v_kmh, gear=None):
    g = gear or gear_at(v_kmh)
    idle = Q1[0] if g == 1 else Q2[0]
    p_engine = ETA_W * (fuel_lph(g, n, v_kmh) - idle) * ENGINES * kw_per_lph()
    p = min(p_env_kw(v_kmh), p_engine)
    f_start = F_START_KN * min(1.0, (RPM1[n] / RPM1[3]) ** 2)
    if v_kmh <= 0:
        return f_start
    return min(f_start, p / (v_kmh / 3.6))


def print_traction():
    print("# Renfe 592.200 tractive effort at the wheel, whole unit (4 engines), kN, linear between rows.")
    print("# RECONSTRUCTED from Salvador Zuriaga 2016 (Fig. 3 rows, Tables 2-3) by tools/stock592.py; basis in README.md:")
    print("# P = min(P_env(v), %.3f x (Q - Q_idle) x 4 engines x %.1f MJ/l), F = min(F_start, P/v)" % (ETA_W, LHV_MJ_PER_L))
    print("# P_env = 745 kW (1 - 0.84 (1 - v/80)^2) below 80 km/h, 745 kW above (Salvador Zuriaga 2016 Fig. 3 notch 6)")
    print("# F_start = 103 kN (Salvador Zuriaga 2016 Fig. 3, notch 3 at rest) x min(1, (rpm/1350)^2); rows below 90 km/h first gear")
    print("# (Table 2 fuel), from 90 km/h second gear (Table 3 fuel): the 89.9 and 90 rows carry the shift")
    print("speed_kmh,n1,n2,n3,n4,n5,n6")
    for v in SPEEDS:
        g = 1 if v < GEAR2_KMH else 2
        cells = ["%.1f" % rule_effort_kn(n, v, g) for n in range(1, 7)]
        print("%g,%s" % (v, ",".join(cells)))


def read_traction(path):
    rows = [r for r in csv.DictReader(l for l in open(path) if not l.startswith("#") and l.strip())]
    sp = [float(r["speed_kmh"]) for r in rows]
    te = [[float(r["n%d" % n]) for r in rows] for n in range(1, 7)]

    def effort(n, v):
        f = te[n - 1]
        if v <= sp[0]:
            return f[0]
        for i in range(1, len(sp)):
            if v <= sp[i]:
                return f[i - 1] + (f[i] - f[i - 1]) * (v - sp[i - 1]) / (sp[i] - sp[i - 1])
        return f[-1]
    return effort


BANDS = [(5, 15), (15, 30), (30, 45), (45, 60), (60, 75), (75, 89.9), (90, 110), (110, 140)]


def efficiency(effort):
    """Tank-to-wheel efficiency (%) of each notch, the mean over each speed band (1 km/h steps)."""
    table = []
    for n in range(1, 7):
        row = []
        for lo, hi in BANDS:
            vals = []
            v = lo
            while v <= hi + 1e-9:
                fuel_kw = fuel_lph(gear_at(v), n, v) * ENGINES * kw_per_lph()
                vals.append(100.0 * effort(n, v) * v / 3.6 / fuel_kw)
                v += 1.0
            row.append((sum(vals) / len(vals), max(vals)))
        table.append(row)
    return table


def print_efficiency(effort):
    t = efficiency(effort)
    print("| notch | " + " | ".join("%g-%g km/h" % b for b in BANDS) + " |")
    print("|---" * (len(BANDS) + 1) + "|")
    for n in range(1, 7):
        print("| %d | " % n + " | ".join("%.1f" % c[0] for c in t[n - 1]) + " |")
    worst = max(c[1] for r in t for c in r)
    print("\nhighest value at any whole km/h: %.1f %%" % worst)


def davis_fit():
    rows = [r for r in csv.DictReader(l for l in open(FIG3) if not l.startswith("#"))]
    g = 9.80665
    v = 0.0
    pts = []
    for r in rows:   # speeds rebuilt from the acceleration column (v^2 += 2 a dx)
        grad = float(r["gradient_permille"] or 4.23)
        pts.append((v * 3.6, float(r["resistance_kN"]) - 135.0 * g * grad / 1000.0))
        v = math.sqrt(v * v + 2.0 * float(r["accel_ms2"]) * 100.0)
    s = [[0.0] * 4 for _ in range(3)]
    for vk, res in pts:
        x = (1.0, vk, vk * vk)
        for i in range(3):
            s[i][3] += x[i] * res
            for j in range(3):
                s[i][j] += x[i] * x[j]
    for i in range(3):   # Gauss-Jordan on the normal equations
        for k in range(3):
            if k != i:
                f = s[k][i] / s[i][i]
                s[k] = [a - f * b for a, b in zip(s[k], s[i])]
    a, b, c = (s[i][3] / s[i][i] for i in range(3))
    print("A = %.3f kN, B = %.5f kN/(km/h), C = %.6f kN/(km/h)^2" % (a, b, c))
    print("| v (km/h) | Fig. 3 resistance - gravity (kN) | fit (kN) | residual (kN) |")
    print("|---|---|---|---|")
    for vk, res in pts:
        fit = a + b * vk + c * vk * vk
        print("| %.1f | %.2f | %.2f | %+.2f |" % (vk, res, fit, res - fit))
    print("R(100) = %.2f kN, R(120) = %.2f kN, R(140) = %.2f kN" %
          tuple(a + b * x + c * x * x for x in (100, 120, 140)))


def main(argv):
    if len(argv) < 2 or argv[1] not in ("traction", "davis", "efficiency"):
        print(__doc__)
        return 2
    if argv[1] == "traction":
        print_traction()
    elif argv[1] == "davis":
        davis_fit()
    else:
        print_efficiency(read_traction(argv[2]) if len(argv) > 2 else rule_effort_kn)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
