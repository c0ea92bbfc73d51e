#!/bin/sh
# optimize on the small lines (release and ASan): the CLI contract, the plan written as a
# script and driven by `run --script` gives the same figures, stops and timing kept.
. tests/sh/lib.sh

"$E" optimize --help >/dev/null || fail "--help exits 0"
"$E" optimize --line test-flat --stock 592 --margin abc >/dev/null 2>&1; [ $? -eq 2 ] || fail "bad --margin exits 2"
"$E" optimize --line test-flat --stock 592 --dv 0 >/dev/null 2>&1; [ $? -eq 2 ] || fail "bad --dv exits 2"
"$E" optimize --line test-stop --stock 592 --from Nowhere >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown station exits 2"
"$E" optimize --line test-stop --stock 592 --from End --to Start >/dev/null 2>&1; [ $? -eq 2 ] || fail "--from after --to exits 2"
"$E" optimize --line lines/nope --stock 592 >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown line exits 2 (as run)"

for l in test-stop test-descent; do
    "$E" optimize --line $l --stock 592 --dv 2 --out "$T/$l.csv" --json >"$T/opt.json" || { fail "$l: optimize"; continue; }
    "$E" run --line $l --stock 592 --script "$T/$l.csv" --json >"$T/run.json" || { fail "$l: run --script"; continue; }
    fo=$(jnum fuel_l "$T/opt.json"); fr=$(jnum fuel_l "$T/run.json")
    [ "$fo" = "$fr" ] || fail "$l: optimize fuel $fo != run --script fuel $fr"
    to=$(jnum time_s "$T/opt.json"); tr=$(jnum time_s "$T/run.json")
    [ "$to" = "$tr" ] || fail "$l: optimize time $to != run --script time $tr"
    for k in late_events decel_events overspeed_events missed_stops; do
        [ "$(jnum $k "$T/run.json")" = 0 ] || fail "$l: $k is not 0"
    done
    grep -q '"status":"finished"' "$T/run.json" || fail "$l: plan does not finish"
    # every timing point no later than scheduled
    sed 's/"delay_s":/\n/g' "$T/run.json" | sed -n '2,$s/^\([-0-9.eE+]*\).*/\1/p' >"$T/delays"
    while read -r d; do le "$d" 0 || fail "$l: a timing point is late by $d s"; done <"$T/delays"
    head -3 "$T/$l.csv" | grep -q "^# line = $l" || fail "$l: script lacks '# line = $l'"
done

# a part of the line: from the middle stop to the end
"$E" optimize --line test-stop --stock 592 --dv 2 --from Middle --json >"$T/part.json" || fail "--from Middle"
grep -q '"segments":1' "$T/part.json" || fail "--from Middle: one segment"

# a timetable no plan keeps: exit 1, what it could not keep on stderr, no script written
cp -r lines/test-stop "$T/tight"
sed -i 's/08:13:00/08:09:30/' "$T/tight/stations.csv"
"$E" optimize --line "$T/tight" --stock 592 --dv 2 --out "$T/tight.csv" >"$T/tight.out" 2>"$T/tight.err"
rc=$?
[ $rc -eq 1 ] || fail "an unkeepable timetable exits $rc, not 1"
grep -q "late at End" "$T/tight.err" || fail "an unkeepable timetable: stderr does not say where it is late: $(cat "$T/tight.err")"
[ ! -e "$T/tight.csv" ] || fail "an unkeepable timetable: the script was written"
[ ! -s "$T/tight.out" ] || fail "an unkeepable timetable: figures printed as if it were a plan"

# a trace that cannot be written: exit 1, the reason, and no figures of a drive that was not made
# (before: "run stopped short at km 0.000 ... saving 100.0 %" on stdout)
"$E" optimize --line test-stop --stock 592 --dv 2 --trace "$T/no/such/dir/t.csv" >"$T/notrace.out" 2>"$T/notrace.err"
rc=$?
[ $rc -eq 1 ] || fail "an unwritable trace exits $rc, not 1"
grep -q "cannot write the trace" "$T/notrace.err" || fail "an unwritable trace: stderr: $(cat "$T/notrace.err")"
[ ! -s "$T/notrace.out" ] || fail "an unwritable trace: figures printed: $(head -2 "$T/notrace.out")"

[ $fails -eq 0 ] && echo "optimize.sh: ok" || { echo "optimize.sh: $fails failures"; exit 1; }
