#!/bin/sh
# A fast subset of bench/wb_cases.sh (issue 14's Must-show table): truth logs (tests/truth.c via
# test_workbench --write-log) on TTOBench geometry imported by `ecodrive import ttobench`.
. tests/sh/lib.sh
. tests/sh/wb.sh
SG="--line tests/lines/tto-stgallen-wil --stock $S"

# Davis x 1.3 on St. Gallen-Wil: davis (before: wind; Davis's B column at -7.3 +- 5.6 x its probe
# was set aside as unphysical though within two standard errors of the range)
$G --write-log tests/lines/tto-stgallen-wil davis 1 "$T/davis.csv" || fail "write-log davis"
$E diagnose "$T/davis.csv" $SG --json >"$T/d.json" || fail "diagnose davis"
[ "$(num "$T/d.json" "d['verdict']")" = davis ] || fail "Davis x 1.3 read as $(num "$T/d.json" "d['verdict']")"
# a line without headings: wind untestable, and said why
[ "$(num "$T/d.json" "[c.get('untestable_why') for c in d['ranking'] if c['effect']=='wind'][0]")" = "the line has no headings" ] \
    || fail "wind testable on a line without headings"

# a straight line with one heading: a Davis change and a wind are one signature; calibrate's fit
# says so (unidentifiable: davis reproduces wind's signature)
mkdir "$T/vk" && cp tests/lines/tto-vasteras-kolback/* "$T/vk/" && printf 'km,heading_deg\n0,250\n' >"$T/vk/heading.csv"
$G --write-log "$T/vk" davis+wind 1 "$T/dw.csv" || fail "write-log davis+wind"
# (issue 24, 5) that Davis is far from any real train (B a tenth of the stock's): calibrate refuses to
# write it, says why and exits 1; --force writes it and the warnings stay
if $E calibrate "$T/dw.csv" --line "$T/vk" --stock $S --out "$T/c1/592" --json >"$T/c1.json" 2>"$T/c1.err"; then
    fail "calibrate davis+wind: an unphysical Davis accepted (exit 0)"
fi
[ ! -e "$T/c1/592" ] || fail "calibrate davis+wind: the rejected stock was written"
grep -q "not written: the calibration is rejected" "$T/c1.err" || fail "calibrate davis+wind: no refusal message"
[ "$(num "$T/c1.json" "d['written']")" = False ] || fail "calibrate davis+wind: JSON says written"
$E calibrate "$T/dw.csv" --line "$T/vk" --stock $S --out "$T/c1/592" --force --json >"$T/c1.json" 2>/dev/null \
    || fail "calibrate davis+wind --force"
[ -f "$T/c1/592/unit.ini" ] || fail "calibrate --force: not written"
num "$T/c1.json" "[w['message'] for s in d['steps'] for w in s['warnings'] if w['kind']=='unidentifiable']" \
    | grep -q "reproduces the signature of wind" || fail "davis+wind on a straight line: no identifiability warning"

# a defective log: calibrate fits no physics to it (before: it screened every effect and kept one)
$G --write-log tests/lines/wb-line none 1 "$T/tacho.csv" tacho || fail "write-log tacho"
$E calibrate "$T/tacho.csv" --line tests/lines/wb-line --stock $S --out "$T/c2/592" --json >"$T/c2.json" || fail "calibrate tacho"
[ "$(num "$T/c2.json" "d['stopped_at']")" = "a defective log" ] && [ "$(num "$T/c2.json" "len(d['steps'])")" -eq 0 ] \
    || fail "calibrate on a tacho 2 % high: $(num "$T/c2.json" "d['stopped_at'], [s['verdict'] for s in d['steps']]")"

# the harsh driver (notch 6 or nothing, late hard braking, a signal stop every ~3 km): many
# starts, still none without a hidden effect
$G --write-log tests/lines/tto-stgallen-wil none 1 "$T/harsh.csv" harsh || fail "write-log harsh"
$E diagnose "$T/harsh.csv" $SG --json >"$T/h.json" || fail "diagnose harsh"
[ "$(num "$T/h.json" "d['verdict']")" = none ] || fail "harsh driver, no hidden effect: $(num "$T/h.json" "d['verdict']")"
[ "$(num "$T/h.json" "d['support']['starts']")" -ge 8 ] || fail "harsh driver: fewer than 8 starts"

# a curve law none of the model's formulas is (0.6 (1000/R)^1.5 kg/t): curve, the nearest formula scaled
$G --write-log tests/lines/tto-stgallen-wil curvelaw 1 "$T/cl.csv" || fail "write-log curvelaw"
$E fit "$T/cl.csv" $SG --effect curve --json >"$T/f.json" || fail "fit curvelaw"
awk -v s="$(num "$T/f.json" "d['params']['scale']")" 'BEGIN { exit !(s > 1.0 && s < 1.5) }' \
    || fail "curve law: scale $(num "$T/f.json" "d['params']")"
# a long log (an hour of valencia-aranjuez, tunnel+mass hidden): once the mass is in, the tunnels
# are significant (p 7e-6) but 2.3 % of the residual, under diagnose's 4 %: calibrate fits that
# small verdict before screening every effect (before: `screen`, 14 s instead of 2.6 s for three logs)
$G --write-log lines/valencia-aranjuez tunnel+mass 1 "$T/va1h.csv" 1h || fail "write-log 1h"
$E calibrate "$T/va1h.csv" --line lines/valencia-aranjuez --stock $S --out "$T/c3/592" --json >"$T/c3.json" || fail "calibrate 1h"
[ "$(num "$T/c3.json" "' '.join(s['verdict'] + ':' + s['how'] for s in d['steps'])")" = "mass:diagnose tunnel:small" ] \
    || fail "calibrate 1 h: steps $(num "$T/c3.json" "[(s['verdict'], s['how']) for s in d['steps']]")"
awk -v r="$(num "$T/c3.json" "d['floor_ratio']")" 'BEGIN { exit !(r <= 1.3) }' || fail "calibrate 1 h: not at the floor"
echo "wb_cases.sh: ok"
