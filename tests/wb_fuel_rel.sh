#!/bin/sh
# The workbench on fuel and on effects outside the first library (issue 24): truth logs
# (tests/truth.c via test_workbench --write-log, fuel counter 0.001 l) on valencia-cuenca (climbs to
# 1140 m; has tunnels) and on TTOBench geometry (tests/lines/tto-yizhuang).  The full table over
# three lines and ten null seeds: bench/wb_fuel_cases.sh.
. tests/sh/lib.sh
. tests/sh/wb.sh
VC="--line lines/valencia-cuenca --stock $S"
YZ="--line tests/lines/tto-yizhuang --stock $S"
between() { awk -v x="$1" -v a="$2" -v b="$3" 'BEGIN { exit !(x >= a && x <= b) }'; }

# null with fuel: none, the fuel model within its floor (finding 1's baseline)
$G --write-log lines/valencia-cuenca none 3 "$T/none.csv" || fail "write-log none"
$E diagnose "$T/none.csv" $VC --json >"$T/d.json" || fail "diagnose none"
[ "$(num "$T/d.json" "d['verdict']")" = none ] || fail "null log: verdict $(num "$T/d.json" "d['verdict']")"
[ "$(num "$T/d.json" "d['fuel']['mismatch']")" = False ] || fail "null log: fuel mismatch $(num "$T/d.json" "d['fuel']")"

# the model against its own log (run --log, the run's options): none, the fuel within its floor
$E run --line valencia-cuenca --stock 592 --driver-model coast --log "$T/model.csv" >/dev/null || fail "run --log"
$E diagnose "$T/model.csv" --line valencia-cuenca --stock 592 --dx 0.1 --nx 1 --json >"$T/d.json" 2>/dev/null \
    || fail "diagnose the model's own log"
[ "$(num "$T/d.json" "d['verdict'] + ' ' + str(d['fuel']['mismatch'])")" = "none False" ] \
    || fail "the model's own log: $(num "$T/d.json" "d['verdict'], d['fuel']['where']")"

# 1. a fuel-only defect (x 1.065 at notches 4-6, motion as the tables): diagnose says fuelscale, on
# the fuel side, at notch 6 (the truth's driver uses 6 or nothing); the fit (notches 4-6) closes it
$G --write-log lines/valencia-cuenca fuel 1 "$T/fuel.csv" || fail "write-log fuel"
$E diagnose "$T/fuel.csv" $VC --json >"$T/d.json" || fail "diagnose fuel"
[ "$(num "$T/d.json" "d['verdict'] + ' ' + d['side']")" = "fuelscale fuel" ] \
    || fail "fuel defect: verdict $(num "$T/d.json" "d['verdict'], d['side']")"
num "$T/d.json" "d['fuel']['where']" | grep -q "notch 6 +6.5 %" || fail "fuel defect: where $(num "$T/d.json" "d['fuel']['where']")"
# before: a fuel-only defect read as nothing (fuelscale left out of the library: unexplained, on fuel)
$E diagnose "$T/fuel.csv" $VC --exclude fuelscale --json >"$T/d.json" || fail "diagnose fuel --exclude"
[ "$(num "$T/d.json" "d['verdict'] + ' ' + d['side']")" = "unexplained fuel" ] \
    || fail "fuel defect, fuelscale left out: $(num "$T/d.json" "d['verdict'], d['side']")"
$E fit "$T/fuel.csv" $VC --effect fuelscale=from_notch:4,to_notch:6 --json >"$T/f.json" || fail "fit fuelscale"
between "$(num "$T/f.json" "d['params']['scale']")" 1.06 1.07 || fail "fuelscale: scale $(num "$T/f.json" "d['params']")"
between "$(num "$T/f.json" "abs(d['after']['fuel_error_pct'])")" 0 0.1 || fail "fuelscale: fuel after $(num "$T/f.json" "d['after']")"
[ "$(num "$T/f.json" "len(d['warnings'])")" = 0 ] || fail "fuelscale: warnings $(num "$T/f.json" "d['warnings']")"

# 2. an auxiliary load: the motion screen alone says traction; the fuel column says aux (more fuel
# at every state, at rest too); the fit recovers 40 kW and closes the speed error to the floor
$G --write-log lines/valencia-cuenca aux 1 "$T/aux.csv" || fail "write-log aux"
$E diagnose "$T/aux.csv" $VC --json >"$T/d.json" || fail "diagnose aux"
[ "$(num "$T/d.json" "d['verdict'] + ' ' + d['motion_verdict']")" = "aux traction" ] \
    || fail "aux: verdict $(num "$T/d.json" "d['verdict'], d['motion_verdict']")"
$E fit "$T/aux.csv" $VC --effect aux --json >"$T/f.json" || fail "fit aux"
between "$(num "$T/f.json" "d['params']['kw']")" 36 44 || fail "aux: kw $(num "$T/f.json" "d['params']")"
between "$(num "$T/f.json" "d['after']['speed_rmse_kmh'] / $(num "$T/d.json" "d['floor_kmh']")")" 0 1.3 \
    || fail "aux: not at the floor after the fit"

# 3. an altitude derate, derate left out of the library: unexplained, above 700 m, under power,
# following altitude under power; with it: derate, 4 %/100 m, to the floor
$G --write-log lines/valencia-cuenca derate 1 "$T/der.csv" || fail "write-log derate"
$E diagnose "$T/der.csv" $VC --exclude derate --json >"$T/d.json" || fail "diagnose derate --exclude"
[ "$(num "$T/d.json" "d['verdict']")" = unexplained ] || fail "derate left out: verdict $(num "$T/d.json" "d['verdict']")"
[ "$(num "$T/d.json" "d['set_aside']")" = traction ] || fail "derate: traction (fuel lower) not set aside by the fuel"
num "$T/d.json" "d['where']['summary']" | grep -q "altitude 700–1200" || fail "derate: where $(num "$T/d.json" "d['where']['summary']")"
[ "$(num "$T/d.json" "d['where']['correlates'][0]['variable']")" = "altitude_m under power" ] \
    || fail "derate: correlates $(num "$T/d.json" "d['where']['correlates'][:2]")"
$E diagnose "$T/der.csv" $VC --json >"$T/d.json" || fail "diagnose derate"
[ "$(num "$T/d.json" "d['verdict']")" = derate ] || fail "derate: verdict $(num "$T/d.json" "d['verdict']")"
$E fit "$T/der.csv" $VC --effect derate --json >"$T/f.json" || fail "fit derate"
between "$(num "$T/f.json" "d['params']['pct_per_100m']")" 3.6 4.4 || fail "derate: $(num "$T/f.json" "d['params']")"
between "$(num "$T/f.json" "d['after']['speed_rmse_kmh'] / $(num "$T/d.json" "d['floor_kmh']")")" 0 1.3 \
    || fail "derate: not at the floor after the fit"

# 4. low adhesion on 2 km of TTOBench geometry (after the first stop, km 2.631): unexplained, at
# that km, though the speed error is near the floor over the whole log; the fit recovers µ 0.06
$G --write-log tests/lines/tto-yizhuang lowadh 1 "$T/la.csv" || fail "write-log lowadh"
$E diagnose "$T/la.csv" $YZ --json >"$T/d.json" || fail "diagnose lowadh"
[ "$(num "$T/d.json" "d['verdict']")" = unexplained ] || fail "lowadh: verdict $(num "$T/d.json" "d['verdict']")"
num "$T/d.json" "d['where']['summary']" | grep -Eq "km (2|3)(–| )" || fail "lowadh: where $(num "$T/d.json" "d['where']['summary']")"
$E fit "$T/la.csv" $YZ --effect lowadh=from_km:2.631,to_km:4.631 --json >"$T/f.json" || fail "fit lowadh"
between "$(num "$T/f.json" "d['params']['mu']")" 0.05 0.07 || fail "lowadh: mu $(num "$T/f.json" "d['params']")"

# 4b. extra resistance on 3 km of St. Gallen-Wil (km 11-14, 4 kg/t, nothing in the library has it
# at a place): unexplained at km 11-14; localres on that stretch recovers 4 kg/t, to the floor
$G --write-log tests/lines/tto-stgallen-wil localres 1 "$T/lr.csv" || fail "write-log localres"
$E diagnose "$T/lr.csv" --line tests/lines/tto-stgallen-wil --stock $S --json >"$T/d.json" || fail "diagnose localres"
[ "$(num "$T/d.json" "d['verdict']")" = unexplained ] || fail "localres: verdict $(num "$T/d.json" "d['verdict']")"
num "$T/d.json" "d['where']['summary']" | grep -q "km 11–14" || fail "localres: where $(num "$T/d.json" "d['where']['summary']")"
$E fit "$T/lr.csv" --line tests/lines/tto-stgallen-wil --stock $S --effect localres=from_km:11,to_km:14 --json >"$T/f.json" \
    || fail "fit localres"
between "$(num "$T/f.json" "d['params']['kg_per_t']")" 3.6 4.4 || fail "localres: $(num "$T/f.json" "d['params']")"
between "$(num "$T/f.json" "d['after']['speed_rmse_kmh'] / $(num "$T/d.json" "d['floor_kmh']")")" 0 1.3 \
    || fail "localres: not at the floor after the fit"

# 5. honest writes: a fit the fit itself rejects (adhesion on a log with no adhesion limit: at its
# bound, no gain) is not written, exit 1, and --force writes it
if $E fit "$T/none.csv" $VC --effect adhesion --write "$T/w/592" >"$T/o.txt" 2>"$T/e.txt"; then
    fail "fit --write of a rejected fit: exit 0"
fi
[ ! -e "$T/w/592" ] || fail "fit --write: the rejected fit was written"
grep -q "not written: the fit is rejected" "$T/e.txt" || fail "fit --write: no refusal ($(cat "$T/e.txt"))"
$E fit "$T/none.csv" $VC --effect adhesion --write "$T/w/592" --force >/dev/null 2>"$T/e.txt" || fail "fit --force"
grep -q "adhesion" "$T/w/592/unit.ini" || fail "fit --write --force: not written"
# 6. calibrate weighs fuel too: a library effect and a fuel defect at once (160 t; x 1.065 at
# notches 4-6): mass first, then, the speed at the floor and the fuel still off, fuelscale
$G --write-log lines/valencia-cuenca mass+fuel 1 "$T/mf.csv" || fail "write-log mass+fuel"
$E calibrate "$T/mf.csv" $VC --out "$T/cmf/592" --json >"$T/c.json" || fail "calibrate mass+fuel"
[ "$(num "$T/c.json" "' '.join(s['verdict'] + ':' + s['how'] for s in d['steps'])")" = "mass:diagnose fuelscale:fuel" ] \
    || fail "calibrate mass+fuel: steps $(num "$T/c.json" "[(s['verdict'], s['how']) for s in d['steps']]")"
between "$(num "$T/c.json" "d['effects']['fuelscale']['scale']")" 1.06 1.07 || fail "calibrate: fuelscale $(num "$T/c.json" "d['effects']")"
grep -q "fuelscale = scale:1.06.*from_notch:4,to_notch:6" "$T/cmf/592/unit.ini" || fail "calibrate: the stock written without fuelscale"
echo "wb_fuel_rel.sh: ok"
