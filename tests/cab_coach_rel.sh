#!/bin/sh
# Issue 29, the cab driven in tmux with a deliberate pattern (release build only): full power
# everywhere, never a coast, braking only at the cab's BRAKE NOW (brake -2.5), power again as
# soon as a lower limit is met.  The results screen names the run's most costly habit in one
# line ("most costly habit: never coasting, +14.4 l (-40 s)"); `coach` names the same habit
# first with its litres, and the cab run's adherence to the advisory (in the band a quarter of
# the distance, the coast cues all missed), judged against what the advisory showed (the run's
# record keeps it, re-plans and all).
TMUX_NAME=ecodrive-coach
. tests/sh/tmux.sh
DB=$TMP/s.db
next_server
$TM new-session -d -s cab -x 100 -y 30 -c "$PWD" \
    "env XDG_DATA_HOME=$TMP/data XDG_CACHE_HOME=$TMP/cache LANG=C.UTF-8 $BIN drive --line demo --db $DB --driver Late; echo EXITED \$?; sleep 60"
wait_for "ready at Villanueva" 20 || fail "the cab did not start"
keys Space
wait_for PAUSED || fail "no pause"
keys 6 n
num() { echo "$S" | sed -n "s/.*$1 *\([0-9.]*\) km\/h.*/\1/p" | head -1; }
t_end=$(( $(date +%s) + 300 ))   # the drive, five minutes at most (the machine may be loaded)
while [ "$(date +%s)" -lt "$t_end" ]; do
    S=$(screen)
    echo "$S" | grep -q "RESULTS" && break
    if echo "$S" | grep -q "BRAKE NOW"; then keys b b b b b; sleep 0.2; continue; fi
    if echo "$S" | grep -q "STOPPED SHORT"; then keys 2; sleep 0.5; continue; fi
    v=$(echo "$S" | sed -n 's/^ *\([0-9.]*\) km\/h *$/\1/p' | head -1)
    crv=$(num "brake crv")
    dist=$(echo "$S" | sed -n 's/^next: .* in \([0-9.]*\) km.*/\1/p' | head -1)
    if echo "$S" | grep -q "BRAKE -"; then
        # braking for a lower limit (the stop still far): power again once under the curve
        if [ -n "$dist" ] && awk "BEGIN { exit !($dist > 1.0 && ${v:-0} + 3 < ${crv:-0}) }"; then keys 6; fi
        echo "$S" | grep -q "at rest" && keys 6
        sleep 0.2
        continue
    fi
    echo "$S" | grep -q "departure time, take power" && keys 6
    if echo "$S" | grep -q "PAUSED"; then
        if echo "$S" | grep -q "no skip: braking point"; then keys Space; else keys n; fi
    fi
    sleep 0.3
done
wait_for "RESULTS" 90 || fail "no results screen at the end of the line"
wait_for "recorded as finished" 20 || fail "the run was not recorded"
screen | grep -Eq "^most costly habit: never coasting, \+[0-9.]+ l \([-+][0-9]+ s\)" || fail "no costliest habit line on the results"
keys q
wait_for "EXITED 0" || fail "q on the results did not exit 0"

XDG_CACHE_HOME=$TMP/cache "$BIN" coach Late --db "$DB" --json > "$TMP/coach.json" || fail "coach failed"
[ "$(jq -r '.habits[0].habit' "$TMP/coach.json")" = no_coast ] || fail "coach names $(jq -r '.habits[0].habit' "$TMP/coach.json") first"
jq -e '.habits[0].litres_per_run > 1' "$TMP/coach.json" >/dev/null || fail "never coasting priced under 1 l"
[ "$(jq .cab_runs "$TMP/coach.json")" = 1 ] || fail "the cab run is not counted as one"
jq -e '.adherence.in_band_share < 0.6 and .adherence.response.coast.missed == .adherence.response.coast.cues and .adherence.litres_off_band > 1' \
    "$TMP/coach.json" >/dev/null || fail "adherence: $(jq -c .adherence "$TMP/coach.json")"
# judged against what the advisory showed (its re-plans), kept with the run (schema v5)
jq -e '.cab_runs_shown == 1 and .per_run[0].adherence.against == "shown"' "$TMP/coach.json" >/dev/null \
    || fail "adherence not against what the advisory showed: $(jq -c '[.cab_runs_shown, .per_run[0].adherence.against]' "$TMP/coach.json")"
[ "$(sqlite3 "$DB" 'SELECT count(*) FROM advice')" = 1 ] || fail "the cab run's record keeps no advice row"
echo "cab_coach: all passed"
