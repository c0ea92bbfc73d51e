#!/bin/sh
# Issue 25, finding 9: the output conventions (docs/formats.md, "Output conventions").
#  1. every number a command prints in its JSON is the shortest text that reads back to the same
#     double (no 1105.7999999999993, no 17 digits where 16 read back);
. tests/sh/lib.sh

# every number of the JSON in file F (strings left out) through tests/sh/shortest.awk
shortest() { # DESC FILE
    n=$((n + 1))
    [ -s "$2" ] || { fail "$1: no output"; return; }
    bad=$(sed 's/"\([^"\\]\|\\.\)*"//g' "$2" | grep -oE -- '-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?' | awk -f tests/sh/shortest.awk | head -3)
    [ -z "$bad" ] || fail "$1: $bad"
}

# --- 1. shortest numbers
"$E" run --line valencia-cuenca --stock 592 --driver-model coast --json >"$T/run.json"
shortest "run --json" "$T/run.json"
"$E" frontier --line demo --stock 592 --points 3 --jobs 1 --json >"$T/frontier.json"
shortest "frontier --json" "$T/frontier.json"
# the stretched timetable in exact hundredths of a second (was 1078.4999999999964)
n=$((n + 1))
grep -q '"allowance_pct":-3,"scheduled_s":1078.5,' "$T/frontier.json" || fail "frontier: -3 % of the demo line: $(head -c 200 "$T/frontier.json")"
"$E" compare tests/data/wb-tunnel.csv --line tests/lines/wb-line --stock tests/stock/r1/592 --json >"$T/compare.json"
shortest "compare --json" "$T/compare.json"
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\ndemo,592,,coast,,,,\ntest-stop,592,,flatout,,,,0.5\n' >"$T/jobs.csv"
"$E" batch "$T/jobs.csv" --jobs 1 >"$T/batch.json"
shortest "batch" "$T/batch.json"
DB="$T/s.db"
"$E" run --line demo --stock 592 --driver-model coast --driver Ana --db "$DB" >/dev/null
"$E" run --line test-stop --stock 592 --driver-model flatout --dx 0.5 --driver Bob --db "$DB" >/dev/null
"$E" scores export --db "$DB" >"$T/export.json"
shortest "scores export" "$T/export.json"
"$E" scores leaderboard --line demo --stock 592 --db "$DB" --json >"$T/lb.json"
shortest "scores leaderboard --json" "$T/lb.json"
"$E" scores report --line demo --stock 592 --db "$DB" --json >"$T/report.json"
shortest "scores report --json" "$T/report.json"

[ "$fails" = 0 ] && echo "outconv.sh: $n cases passed" || { echo "outconv.sh: $fails of $n cases failed" >&2; exit 1; }
