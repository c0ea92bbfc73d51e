#!/bin/sh
# make bench: the workbench's times (issue 14) on truth logs (tests/truth.c, "tunnel+mass" hidden:
# T_f 2, 160 t for the stock's 135 t) of lines/valencia-aranjuez (350 km, 24 stations):
#   - compare + diagnose + fit --effect mass of the whole run, a 4-hour 1 Hz log (≈ 14 600 rows);
#     target ≤ 1 s;
#   - calibrate of three 1-hour logs (the recorder stopped after an hour; seeds 1-3); target ≤ 5 s.
# Wall time and CPU time (user + sys) of the commands; on a loaded machine the CPU time is the
# figure (the targets are for one free core).
set -e
B=${REL:-build/rel}
E=$B/ecodrive
G=$B/tests/test_workbench
T=$(mktemp -d /tmp/ecodrive-wbbench-XXXXXX)
trap 'rm -rf "$T"' EXIT
LINE=lines/valencia-aranjuez
$G --write-log $LINE tunnel+mass 1 "$T/run4h.csv"
for s in 1 2 3; do $G --write-log $LINE tunnel+mass $s "$T/h$s.csv" 1h; done
L="--line $LINE --stock tests/stock/r1/592"
tm() { out=$1; shift; /usr/bin/time -a -o "$T/$out" -f "%e %U %S" "$@" >/dev/null; }
tm a $E compare "$T/run4h.csv" $L
tm a $E diagnose "$T/run4h.csv" $L
tm a $E fit "$T/run4h.csv" $L --effect mass
tm b $E calibrate "$T/h1.csv" "$T/h2.csv" "$T/h3.csv" $L --out "$T/cal/592"
# the fuel side (issue 24): a 4-hour log whose engines carry a 40 kW hotel load, diagnosed (the fuel
# model at every interval, the fuel-side candidates, the confirming replays) and fitted
$G --write-log $LINE aux 1 "$T/aux4h.csv"
tm c $E compare "$T/aux4h.csv" $L
tm c $E diagnose "$T/aux4h.csv" $L
tm c $E fit "$T/aux4h.csv" $L --effect aux
n4=$(grep -vc '^#' "$T/run4h.csv"); n1=$(grep -vc '^#' "$T/h1.csv")
steps=$($E calibrate "$T/h1.csv" "$T/h2.csv" "$T/h3.csv" $L --out "$T/cal2/592" --json |
        python3 -c "import json,sys; d=json.load(sys.stdin); print(' > '.join(s['verdict'] for s in d['steps']), '%.2f x floor' % d['floor_ratio'])")
awk -v n4="$n4" -v n1="$n1" -v steps="$steps" '
    FILENAME ~ /\/a$/ { aw += $1; ac += $2 + $3 }
    FILENAME ~ /\/b$/ { bw += $1; bc += $2 + $3 }
    FILENAME ~ /\/c$/ { cw += $1; cc += $2 + $3 }
    END {
        printf "workbench: compare + diagnose + fit of a %d-row 1 Hz log (%.1f h)   wall %.2f s, CPU %.2f s   (target 1 s: %s)\n",
               n4, n4 / 3600, aw, ac, ac <= 1 ? "ok" : "OVER"
        printf "workbench: calibrate of three %d-row logs (%s)   wall %.2f s, CPU %.2f s   (target 5 s: %s)\n",
               n1, steps, bw, bc, bc <= 5 ? "ok" : "OVER"
        printf "workbench: compare + diagnose + fit of a %d-row 1 Hz log with fuel and a 40 kW hotel load (verdict aux)   wall %.2f s, CPU %.2f s   (target 1 s: %s)\n",
               n4, cw, cc, cc <= 1 ? "ok" : "OVER" }' "$T/a" "$T/b" "$T/c"
