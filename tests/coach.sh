#!/bin/sh
# Issue 29, coach: a trainer's week.  Three drivers over seven days on demo (and Ana once on
# test-flat): Ana drives flat out with hard braking on days 1–3, then (coached) the coast
# driver at Vt 0.87 braking at 0.5 m/s² on days 4–7; Ben is the coast driver at Vt 0.95 every
# day; Chen flat out every day.  `coach Ana` names her costliest habit with a trend that
# improves (litres a run falling per week), Ben's trend is flat, the fitted model of each is
# the one that drove (Ben: coast, Vt 0.95 ± 0.02, D 0.80 ± 0.05), --as-driver-model gives
# options `run` takes, --line and --since select runs, --plot writes a PNG, --class is refused.
set -u
. tests/sh/lib.sh
lsan_ignore_fontconfig
DB="$T/week.db"
q() { sqlite3 "$DB" "$1"; }
day() { q "UPDATE runs SET date = '2026-03-0$2T0$3:00:00.000Z' WHERE id = (SELECT id FROM runs WHERE driver = '$1' ORDER BY rowid DESC LIMIT 1)"; }

for d in 1 2 3 4 5 6 7; do
    if [ "$d" -le 3 ]; then
        expect_rc 0 "$E" run --line demo --driver-model flatout --brake-rate 0.8 --driver Ana --db "$DB"
    else
        expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.87 --brake-rate 0.5 --driver Ana --db "$DB"
    fi
    day Ana $d 8
    expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.95 --brake-rate 0.8 --driver Ben --db "$DB"
    day Ben $d 9
    expect_rc 0 "$E" run --line demo --driver-model flatout --brake-rate 0.6 --driver Chen --db "$DB"
    day Chen $d 7
done
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver Ana --db "$DB"
day Ana 7 9
[ "$(q "SELECT count(*) FROM runs")" = 22 ] || fail "22 runs expected"

# Ana: 8 runs; on demo alone 7; her costliest habit improves over the week
expect_rc 0 "$E" coach Ana --db "$DB" --json
[ "$(jq .runs "$T/out")" = 8 ] || fail "Ana: 8 runs coached, got $(jq .runs "$T/out")"
expect_rc 0 "$E" coach Ana --db "$DB" --line demo --json
cp "$T/out" "$T/ana.json"
[ "$(jq .runs "$T/ana.json")" = 7 ] || fail "Ana on demo: 7 runs"
for k in driver runs driver_model habits gap_l_per_run explained_l_per_run together_l_per_run per_run; do
    [ "$(jq "has(\"$k\")" "$T/ana.json")" = true ] || fail "coach --json lacks $k"
done
for k in habit litres_per_run seconds_per_run runs trend_per_week; do
    [ "$(jq ".habits[0] | has(\"$k\")" "$T/ana.json")" = true ] || fail "coach --json habits[] lack $k"
done
for k in model vt coast_below brake_rate_ms2 rmse_kmh; do
    [ "$(jq ".driver_model | has(\"$k\")" "$T/ana.json")" = true ] || fail "coach --json driver_model lacks $k"
done
top=$(jq -r '.habits[0].habit' "$T/ana.json")
trend=$(jq '.habits[0].trend_per_week' "$T/ana.json")
lit=$(jq '.habits[0].litres_per_run' "$T/ana.json")
lt 0 "$lit" || fail "Ana's top habit $top costs $lit l a run"
lt "$trend" -0.5 || fail "Ana's top habit $top: trend $trend l/week, expected an improvement"
# a trend is within a leaderboard group: over every line (Ana's test-flat run its own group of
# one) the same slope as on demo alone
expect_rc 0 "$E" coach Ana --db "$DB" --json
all_trend=$(jq ".habits[] | select(.habit == \"$top\") | .trend_per_week" "$T/out")
[ "$all_trend" = "$trend" ] || fail "trend of $top over every line $all_trend, on demo $trend"
# habits most costly first; each run's gap falls from days 1-3 to days 4-7
jq -e '[.habits[].litres_per_run] as $l | $l == ($l | sort | reverse)' "$T/ana.json" >/dev/null || fail "habits not most costly first"
jq -e '(.per_run[0:3] | map(.gap_l) | min) > (.per_run[3:] | map(.gap_l) | max)' "$T/ana.json" >/dev/null \
    || fail "Ana's gap to the plan does not fall after day 3"
# --since: only days 4-7, the flat-out habit gone
expect_rc 0 "$E" coach Ana --db "$DB" --line demo --since 2026-03-04 --json
[ "$(jq .runs "$T/out")" = 4 ] || fail "--since 2026-03-04: 4 runs"
[ "$(jq -r .driver_model.model "$T/out")" = coast ] || fail "Ana from day 4 is a coast driver"

# Ben: the same every day: a flat trend; his model is what drove
expect_rc 0 "$E" coach Ben --db "$DB" --json
cp "$T/out" "$T/ben.json"
[ "$(jq .runs "$T/ben.json")" = 7 ] || fail "Ben: 7 runs"
bt=$(jq '.habits[0].trend_per_week' "$T/ben.json")
awk -v t="$bt" 'BEGIN { exit !(t < 0.01 && t > -0.01) }' || fail "Ben's trend $bt l/week, expected flat"
[ "$(jq -r .driver_model.model "$T/ben.json")" = coast ] || fail "Ben is a coast driver"
awk -v v="$(jq .driver_model.vt "$T/ben.json")" -v d="$(jq .driver_model.brake_rate_ms2 "$T/ben.json")" \
    'BEGIN { exit !(v > 0.93 && v < 0.97 && d > 0.75 && d < 0.85) }' || fail "Ben's model: $(jq -c .driver_model "$T/ben.json")"

# --as-driver-model: options run takes, and the run they make is Ben's
expect_rc 0 "$E" coach Ben --db "$DB" --as-driver-model
args=$(cat "$T/out")
case "$args" in "--driver-model coast --vt 0.9"[3-6]*" --coast-below "*" --brake-rate 0."[78]*) ;; *) fail "Ben as a driver model: $args" ;; esac
# shellcheck disable=SC2086
expect_rc 0 "$E" run --line demo $args --json
[ "$(jq -r .status "$T/out")" = finished ] || fail "run with Ben's model did not finish"

# Chen: flat out
expect_rc 0 "$E" coach Chen --db "$DB" --json
[ "$(jq -r .driver_model.model "$T/out")" = flatout ] || fail "Chen is a flatout driver: $(jq -c .driver_model "$T/out")"

# the table, the one thing to change first, the plot
expect_rc 0 "$E" coach Ana --db "$DB" --line demo --plot "$T/ana.png"
[ -n "${COACH_KEEP:-}" ] && cp "$T/out" "$T/ana.png" "$COACH_KEEP"/
has "change first"
has "replaced together"
has "driver model"
[ "$(head -c 4 "$T/ana.png" | od -An -c | tr -d ' ')" = "211PNG" ] || fail "--plot wrote no PNG"
# refused: --class (no class in the store), a bad date, an unknown option
expect_rc 2 "$E" coach Ana --db "$DB" --class A
expect_rc 2 "$E" coach Ana --db "$DB" --since 2026-02-30
expect_rc 2 "$E" coach --db "$DB"
# a driver with no runs: nothing to coach, not an error
expect_rc 0 "$E" coach Nobody --db "$DB" --json
[ "$(jq .runs "$T/out")" = 0 ] || fail "Nobody: 0 runs"

# --log: the driver model fitted to a measured run (here a trace, whose columns a log has), no store
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.90 --brake-rate 0.7 --trace "$T/vt90.csv"
expect_rc 0 "$E" coach --log "$T/vt90.csv" --line demo --json
awk -v v="$(jq .driver_model.vt "$T/out")" -v d="$(jq .driver_model.brake_rate_ms2 "$T/out")" \
    'BEGIN { exit !(v > 0.88 && v < 0.92 && d > 0.65 && d < 0.75) }' || fail "--log: $(jq -c .driver_model "$T/out")"
expect_rc 0 "$E" coach --log tests/data/wb-none.csv --line tests/lines/wb-line
has "--driver-model coast --vt 0.9"
expect_rc 2 "$E" coach Ana --log "$T/vt90.csv" --line demo
expect_rc 2 "$E" coach --log "$T/vt90.csv"

[ "$fails" -eq 0 ] && echo "coach: all passed"
exit $((fails > 0))
