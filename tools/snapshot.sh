#!/bin/sh
# snapshot.sh OUT — the outputs a behaviour-preserving change must keep byte-identical (issue 12):
# traces and --json of the coast, flatout and optimizer runs on every shipped line, the workbench's
# --json on the test logs, and the score store's leaderboards and content hash after a scripted series
# of runs.  Compare two snapshots with `diff -r`.  Uses ./build/rel/ecodrive (make build/rel/ecodrive).
set -e
OUT=${1:?usage: tools/snapshot.sh OUT}
E=${ECODRIVE:-./build/rel/ecodrive}
mkdir -p "$OUT"
export XDG_DATA_HOME="$OUT/xdg" XDG_CACHE_HOME="$OUT/xdg-cache"
# every output's started_utc one fixed time (docs/formats.md, "Output conventions")
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1798153265}
for l in demo valencia-cuenca cuenca-aranjuez valencia-aranjuez test-flat test-slope test-stop test-descent; do
    for d in coast flatout; do
        "$E" run --line $l --stock 592 --driver-model $d --trace "$OUT/$l-$d.csv" --json > "$OUT/$l-$d.json"
    done
    "$E" optimize --line $l --stock 592 --out "$OUT/$l-plan.csv" --json > "$OUT/$l-plan.json" 2>"$OUT/$l-plan.err" || echo "exit $?" >> "$OUT/$l-plan.err"
    [ -s "$OUT/$l-plan.csv" ] && "$E" run --line $l --stock 592 --script "$OUT/$l-plan.csv" --trace "$OUT/$l-plan-trace.csv" --json > "$OUT/$l-plan-run.json"
done
for log in none tunnel defects; do
    for c in compare diagnose; do
        "$E" $c tests/data/wb-$log.csv --line tests/lines/wb-line --stock tests/stock/r1/592 --json > "$OUT/wb-$log-$c.json" 2>&1 || true
    done
done
"$E" fit tests/data/wb-tunnel.csv --line tests/lines/wb-line --stock tests/stock/r1/592 --effect tunnel --json > "$OUT/wb-tunnel-fit.json" 2>&1 || true
DB="$OUT/scores.db"
for drv in Ana "Núñez Ñandú" Bob; do
    for d in coast flatout; do
        "$E" run --line demo --stock 592 --driver-model $d --driver "$drv" --db "$DB" > /dev/null
    done
done
"$E" run --line test-stop --stock 592 --driver-model coast --driver Ana --db "$DB" > /dev/null
"$E" scores leaderboard --line demo --stock 592 --db "$DB" --json > "$OUT/leaderboard.json"
"$E" scores leaderboard --line test-stop --stock 592 --db "$DB" --json > "$OUT/leaderboard-stop.json"
"$E" scores export --db "$DB" > "$OUT/export.json"
"$E" scores history --driver Ana --db "$DB" > /dev/null 2>&1 || true
rm -rf "$OUT/xdg" "$OUT/xdg-cache" "$DB" "$DB"-*
# what changes from run to run by design: wall-clock figures, run ids, dates
for f in "$OUT"/*.json; do
    sed -i 's/"elapsed_s":[-0-9.e]*/"elapsed_s":-/g; s/"id":"[0-9a-f]*"/"id":"-"/g; s/"run":"[0-9a-f]*"/"run":"-"/g; s/"date":"[^"]*"/"date":"-"/g' "$f"
done
# the version a written CSV names (`# written by ecodrive 0.25 (abc1234):`) changes with every commit
for f in "$OUT"/*.csv; do
    sed -i 's/^# written by ecodrive [^:]*:/# written by ecodrive:/' "$f"
done
echo "snapshot in $OUT"
