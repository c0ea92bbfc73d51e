#!/bin/sh
# Joint fits, the noise floor and calibrate (issue 14 part B) on truth logs with two hidden
# effects at once (tests/truth.c "tunnel+mass": T_f 2 and 160 t for the stock's 135 t),
# written here by test_workbench --write-log; the truth's speed noise is σ 0.4 km/h.
. tests/sh/lib.sh
. tests/sh/wb.sh
L="--line tests/lines/wb-line"
for s in 1 2 3; do $G --write-log tests/lines/wb-line tunnel+mass $s "$T/tm$s.csv" || fail "write-log $s"; done

# the noise floor from the log's own speed: σ 0.4 km/h ± 10 %
$E fit "$T/tm1.csv" $L --stock $S --effect mass --json --write "$T/s1/592" >"$T/f1.json" || fail "fit mass"
awk -v f="$(num "$T/f1.json" "d['floor_kmh']")" 'BEGIN { exit !(f > 0.36 && f < 0.44) }' || fail "noise floor not 0.4 km/h"

# the three-command loop: mass first (the tunnel missing biases it), then the tunnel refits the
# mass with it (before: mass stayed at its biased value, 1.23 km/h = 3 × the floor)
$E diagnose "$T/tm1.csv" $L --stock "$T/s1/592" --json | grep -q '"verdict":"tunnel"' || fail "diagnose after mass: not tunnel"
$E fit "$T/tm1.csv" $L --stock "$T/s1/592" --effect tunnel --json >"$T/f2.json" || fail "joint fit"
m=$(num "$T/f2.json" "d['all_params']['mass']['mass_t']"); tf=$(num "$T/f2.json" "d['params']['factor']")
r=$(num "$T/f2.json" "d['after']['speed_rmse_kmh']/d['floor_kmh']")
awk -v m="$m" -v t="$tf" -v r="$r" 'BEGIN { exit !(m > 158.4 && m < 161.6 && t > 1.9 && t < 2.1 && r <= 1.3) }' \
    || fail "joint fit: mass $m (160), factor $tf (2), after $r x floor (<= 1.3)"
grep -q '"warnings":\[\]' "$T/f2.json" || fail "joint fit warns: $(cat "$T/f2.json")"
$E fit "$T/tm1.csv" $L --stock "$T/s1/592" --effect tunnel --hold mass --json >"$T/f3.json" || fail "fit --hold"
awk -v m="$(num "$T/f3.json" "d['all_params'].get('mass', {'mass_t': 0})['mass_t']")" 'BEGIN { exit !(m == 0) }' \
    || fail "--hold mass refitted mass"
grep -q '"mass":' "$T/f3.json" && fail "--hold: mass among all_params"
$E fit "$T/tm1.csv" $L --stock "$T/s1/592" --effect tunnel | grep -q "^next: " || fail "fit prints no next:"

# a fit that gains nothing: no_gain, and no "add to the stock" line
$E fit tests/data/wb-none.csv $L --stock $S --effect tunnel --json | grep -q '"kind":"no_gain"' || fail "no no_gain warning"
$E fit tests/data/wb-none.csv $L --stock $S --effect tunnel >"$T/f4.txt"
grep -q "add to the stock" "$T/f4.txt" && fail "a fit with warnings says add it to the stock"

# diagnose: near the floor once both are in; --plot writes a PNG
$E fit "$T/tm1.csv" $L --stock "$T/s1/592" --effect tunnel --write "$T/s2/592" >/dev/null || fail "fit --write"
$E diagnose "$T/tm1.csv" $L --stock "$T/s2/592" --plot "$T/d.png" >"$T/d.txt" || fail "diagnose --plot"
grep -q "near it, nothing more" "$T/d.txt" || fail "diagnose does not say the error is near the floor"
head -c 8 "$T/d.png" | od -c | grep -q "P   N   G" || fail "diagnose --plot wrote no PNG"

# calibrate over two logs, the third held out: both effects, ≤ 1.3 × the floor, a new stock
$E calibrate "$T/tm1.csv" "$T/tm2.csv" $L --stock $S --out "$T/cal/592" --validate "$T/tm3.csv" --json >"$T/c.json" \
    || fail "calibrate"
r=$(num "$T/c.json" "d['after']['speed_rmse_kmh']/d['floor_kmh']")
m=$(num "$T/c.json" "d['effects']['mass']['mass_t']"); tf=$(num "$T/c.json" "d['effects']['tunnel']['factor']")
v=$(num "$T/c.json" "d['validation'][0]['speed_rmse_kmh']/d['validation'][0]['floor_kmh']")
awk -v m="$m" -v t="$tf" -v r="$r" -v v="$v" 'BEGIN { exit !(m > 158.4 && m < 161.6 && t > 1.9 && t < 2.1 && r <= 1.3 && v <= 1.3) }' \
    || fail "calibrate: mass $m, factor $tf, after $r x floor, held-out $v x floor"
[ "$(num "$T/c.json" "len(d['steps'])")" -eq 2 ] || fail "calibrate: not two steps"
grep -q '^tunnel = factor:' "$T/cal/592/unit.ini" && grep -q '^mass = mass_t:' "$T/cal/592/unit.ini" || fail "calibrate --out: effects"
$E compare "$T/tm3.csv" $L --stock "$T/cal/592" --json | grep -q '"speed_rmse_kmh":0\.[0-5]' || fail "compare with the calibrated stock"
# never over the stock it read, nor over anything
mkdir -p "$T/own" && cp -r $S "$T/own/592"
$E calibrate "$T/tm1.csv" $L --stock "$T/own/592" --out "$T/own/592/" >/dev/null 2>"$T/e.txt"; rc=$?
[ $rc -eq 2 ] && grep -q "is the stock directory it read" "$T/e.txt" || fail "calibrate --out onto its stock: exit $rc"
diff -r "$T/own/592" $S >/dev/null || fail "calibrate --out onto its stock changed it"
$E calibrate "$T/tm1.csv" $L --stock $S >/dev/null 2>&1; [ $? -eq 2 ] || fail "calibrate without --out"
echo "calibrate.sh: ok"
