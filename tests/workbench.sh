#!/bin/sh
# Model workbench from the command line: compare / diagnose / fit on the committed
# logs tests/data/wb-*.csv (made by `build/rel/tests/test_workbench --write-logs DIR`,
# see tests/test_workbench.c), refusals, repaired logs, plots and --write.
. tests/sh/lib.sh
L="--line tests/lines/wb-line --stock tests/stock/r1/592"
lsan_ignore_fontconfig
fail() { echo "FAIL: $*" >&2; exit 1; }

# compare: the docs/formats.md keys, numbers that fit a clean log
$E compare tests/data/wb-none.csv $L --json >"$T/c.json" || fail "compare exits non-zero"
for k in speed_rmse_kmh time_error_s time_error_pct fuel_error_l fuel_error_pct fit_pct worst; do
    grep -q "\"$k\":" "$T/c.json" || fail "compare --json lacks $k"
done
# where it fails: error tables by speed band and by feature, added beside docs/formats.md's keys
$E compare tests/data/wb-tunnel.csv $L --json >"$T/c2.json" || fail "compare tunnel --json"
python3 -c "
import json, sys
d = json.load(open('$T/c2.json'))
f = {x['feature']: x for x in d['by_feature']}
assert len(d['by_speed']) == 5 and sum(b['samples'] for b in d['by_speed']) > 1000, d['by_speed']
assert f['tunnel']['growth_kmh_per_km'] > 2 and abs(f['elsewhere']['growth_kmh_per_km']) < 0.5, f
" || fail "compare --json: by_speed / by_feature"
$E compare tests/data/wb-tunnel.csv $L | grep -q "^  tunnel .* km/h per km over" || fail "compare prints no feature table"
$E compare tests/data/wb-tunnel.csv $L --trace "$T/t.csv" --plot "$T/c.svg" >"$T/c.txt" || fail "compare --trace --plot"
grep -v '^#' "$T/t.csv" | head -1 | grep -q "speed_kmh,model_speed_kmh" || fail "trace header"
[ "$(wc -l <"$T/t.csv")" -gt 1000 ] || fail "trace rows"
grep -q "<svg" "$T/c.svg" || fail "compare --plot wrote no SVG"
grep -q "tunnel Tunel" "$T/c.txt" || fail "compare names no tunnel among the worst stretches"

# diagnose: the hidden tunnel, and none on the clean log
$E diagnose tests/data/wb-tunnel.csv $L --json | grep -q '"verdict":"tunnel"' || fail "diagnose misses the tunnel"
$E diagnose tests/data/wb-none.csv $L --json | grep -q '"verdict":"none"' || fail "diagnose sees an effect in the clean log"

# fit: tunnel factor 2 within 10 %, error falls, --write, --plot PNG
$E fit tests/data/wb-tunnel.csv $L --effect tunnel --json --write "$T/fitted/592" --plot "$T/f.png" >"$T/f.json" || fail "fit"
f=$(sed "s/.*\"params\":{\"factor\":\([0-9.]*\).*/\1/" "$T/f.json")
awk -v f="$f" 'BEGIN { exit !(f > 1.8 && f < 2.2) }' || fail "fitted tunnel factor $f is not 2 ± 10 %"
grep -q '^tunnel = factor:' "$T/fitted/592/unit.ini" || fail "--write: no [effects] line"
[ -s "$T/fitted/592/traction.csv" ] || fail "--write: stock not copied"
head -c 8 "$T/f.png" | od -c | grep -q "P   N   G" || fail "fit --plot wrote no PNG"
$E compare tests/data/wb-tunnel.csv --line tests/lines/wb-line --stock "$T/fitted/592" --json | grep -q '"speed_rmse_kmh":0\.' \
    || fail "compare with the fitted stock is not below 1 km/h"

# fit --write onto the stock it read (issue 14, finding 7: it truncated traction.csv, fuel.csv and
# README.md to 0 bytes, exit 0): refused with exit 2 however DIR is spelled, the stock untouched;
# a new DIR is written whole through a temporary directory renamed into place
mkdir -p "$T/w7" && cp -r tests/stock/r1/592 "$T/w7/592" && ln -s 592 "$T/w7/ln"
for d in "$T/w7/592" "$T/w7/592/" "$T/w7/592//" "$T/w7/./592" "$T/w7/ln" "$T/w7/ln/"; do
    out=$($E fit tests/data/wb-tunnel.csv --line tests/lines/wb-line --stock "$T/w7/592" --effect tunnel --write "$d" 2>&1 >/dev/null); rc=$?
    [ $rc -eq 2 ] || fail "fit --write $d onto its own stock: exit $rc, expected 2"
    echo "$out" | grep -q "is the stock directory it read" || fail "fit --write $d: message '$out'"
done
diff -r "$T/w7/592" tests/stock/r1/592 >/dev/null || fail "fit --write onto its own stock changed it"
out=$($E fit tests/data/wb-tunnel.csv $L --effect tunnel --write "$T/fitted/592" 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] || fail "fit --write over a non-empty directory: exit $rc, expected 2"
echo "$out" | grep -q "exists and is not empty" || fail "fit --write over a non-empty directory: message '$out'"
grep -q '^tunnel = factor:' "$T/fitted/592/unit.ini" || fail "a refused --write changed the directory"
mkdir "$T/w7/empty"
$E fit tests/data/wb-tunnel.csv $L --effect tunnel --write "$T/w7/empty/" >/dev/null || fail "fit --write into an empty directory"
[ "$(ls "$T/w7/empty" | wc -l)" -eq "$(ls tests/stock/r1/592 | wc -l)" ] || fail "fit --write: not the whole stock"
[ -z "$(ls -A "$T/w7" | grep tmp)" ] || fail "fit --write left a temporary directory"

# a log of another line or stock is refused with FILE:LINE
out=$($E compare tests/data/wb-none.csv --line demo --stock tests/stock/r1/592 2>&1); rc=$?
[ $rc -eq 1 ] || fail "another line: exit $rc, expected 1"
echo "$out" | grep -q "^tests/data/wb-none.csv:2: recorded for line 'wb-line'" || fail "another line: message '$out'"
mkdir -p "$T/599" && cp stock/592/* "$T/599/"
out=$($E diagnose tests/data/wb-none.csv --line tests/lines/wb-line --stock "$T/599" 2>&1); rc=$?
[ $rc -eq 1 ] || fail "another stock: exit $rc"
echo "$out" | grep -q "wb-none.csv:3: recorded for stock '592'" || fail "another stock: message '$out'"

# gaps, repeated timestamps, a GPS jump: reported, handled
out=$($E compare tests/data/wb-defects.csv $L 2>&1) || fail "defects log: non-zero exit"
echo "$out" | grep -q "1 gap(s), 2 repeated timestamp(s), 1 GPS jump(s)" || fail "defects not reported"
$E diagnose tests/data/wb-defects.csv $L --json 2>/dev/null | grep -q '"verdict":"none"' || fail "defects log: diagnose"

# usage errors exit 2
$E compare $L >/dev/null 2>&1; [ $? -eq 2 ] || fail "compare without a log"
$E fit tests/data/wb-none.csv $L >/dev/null 2>&1; [ $? -eq 2 ] || fail "fit without --effect"
$E fit tests/data/wb-none.csv $L --effect nosuch >/dev/null 2>&1; [ $? -eq 2 ] || fail "fit of an unknown effect"
$E compare tests/data/wb-none.csv $L --plot "$T/x.gif" >/dev/null 2>&1; [ $? -eq 1 ] || fail "unknown plot format"
$E compare --help | grep -q "usage: ecodrive compare" || fail "compare --help"
echo "workbench.sh: ok"
