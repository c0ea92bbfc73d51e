#!/bin/sh
# Issue 25, finding 9: the output conventions (docs/formats.md, "Output conventions").
#  1. every number a command prints in its JSON is the shortest text that reads back to the same
#     double (no 1105.7999999999993, no 17 digits where 16 read back);
#  2. the UTC time of the start beside the clock: "started_utc" in every JSON, `# started_utc =` in
#     every CSV written (SOURCE_DATE_EPOCH when set: tests/sh/lib.sh sets it);
#  3. a unit for every column of every CSV written: in its name, else in docs/formats.md's tables;
#  4. provenance comments on every CSV written (# line, # stock, # written by, # started_utc), and
#     each file read back by the program's readers, which skip them.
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
# the fuel counter's figures in its own decimals (3 in the log): 0.001, not 0.0009999999999976694
n=$((n + 1))
grep -q '"resolution_l":0.001,' "$T/compare.json" && ! grep -qE '"measured_l":[0-9]+\.[0-9]{4,}' "$T/compare.json" \
    || fail "compare --json: the counter's figures: $(grep -oE '"(measured|resolution)_l":[0-9.e-]*' "$T/compare.json" | head -4)"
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

# --- 2. started_utc: SOURCE_DATE_EPOCH's (lib.sh: 1798153265), in every JSON and CSV written
S='2026-12-24T23:01:05Z'
for f in run frontier compare lb report; do
    n=$((n + 1))
    grep -q "\"started_utc\":\"$S\"" "$T/$f.json" || fail "$f.json: no started_utc $S: $(tail -c 120 "$T/$f.json")"
done
n=$((n + 1))
[ "$(grep -c "\"started_utc\":\"$S\"" "$T/batch.json")" = 2 ] || fail "batch: a started_utc per job line: $(cat "$T/batch.json" | cut -c1-80)"
n=$((n + 1))
head -c 100 "$T/export.json" | grep -q "^{\"schema_version\":[0-9]*,\"started_utc\":\"$S\",\"runs\":" || fail "export: $(head -c 80 "$T/export.json")"
"$E" scores check --db "$DB" --json >"$T/check.json"
n=$((n + 1))
grep -q "\"started_utc\":\"$S\"" "$T/check.json" || fail "scores check --json: $(cat "$T/check.json")"
"$E" run --line test-stop --stock 592 --driver-model coast --dx 0.5 --trace "$T/t.csv" --log "$T/l.csv" >/dev/null
for f in t l; do
    n=$((n + 1))
    grep -qx "# started_utc = $S" "$T/$f.csv" || fail "$f.csv: no '# started_utc = $S': $(head -5 "$T/$f.csv")"
done
# the clock's own when SOURCE_DATE_EPOCH is unset (or not a whole number)
for sde in unset bad; do
    a=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    if [ $sde = unset ]; then
        env -u SOURCE_DATE_EPOCH "$E" run --line test-stop --stock 592 --driver-model coast --dx 0.5 --json >"$T/now.json"
    else
        SOURCE_DATE_EPOCH=soon "$E" run --line test-stop --stock 592 --driver-model coast --dx 0.5 --json >"$T/now.json"
    fi
    b=$(date -u +%Y-%m-%dT%H:%M:%SZ)
    got=$(sed -n 's/.*"started_utc":"\([^"]*\)".*/\1/p' "$T/now.json")
    n=$((n + 1))
    echo "$got" | grep -qE '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}Z$' && awk -v a="$a" -v b="$b" -v g="$got" 'BEGIN { exit !(a <= g && g <= b) }' \
        || fail "started_utc with SOURCE_DATE_EPOCH $sde: '$got', not between $a and $b"
done

# --- 3 and 4: every CSV the program writes
"$E" optimize --line test-stop --stock 592 --out "$T/plan.csv" >/dev/null 2>&1 || fail "optimize test-stop"
"$E" compare "$T/l.csv" --line test-stop --stock 592 --trace "$T/wt.csv" >/dev/null 2>"$T/err" || fail "compare the model's own log"
for c in "leaderboard --line demo" "report --line demo" "history --driver Ana" "export"; do
    f=$(echo "$c" | cut -d' ' -f1)
    "$E" scores $c --csv --db "$DB" >"$T/sc-$f.csv" || fail "scores $c --csv"
done
for f in t l plan wt sc-leaderboard sc-report sc-history sc-export; do
    n=$((n + 1))
    grep -q '^# written by ecodrive [0-9]' "$T/$f.csv" && grep -qx "# started_utc = $S" "$T/$f.csv" \
        || fail "$f.csv: no provenance: $(head -4 "$T/$f.csv")"
    case $f in sc-history | sc-export) ;; *)
        n=$((n + 1))
        grep -q '^# line = ' "$T/$f.csv" && grep -q '^# stock = 592$' "$T/$f.csv" || fail "$f.csv: no # line / # stock: $(head -4 "$T/$f.csv")" ;;
    esac
    # the comments come before the header, nowhere else
    n=$((n + 1))
    awk '/^#/ && seen { bad = 1 } !/^#/ { seen = 1 } END { exit bad }' "$T/$f.csv" || fail "$f.csv: a comment after the header"
    # 3. every column's unit: a unit in the name, a text column, else docs/formats.md's tables say it
    for col in $(grep -v '^#' "$T/$f.csv" | head -1 | tr ',' ' '); do
        case $col in
        *_s | *_km | *_kmh | *_l | *_kg | *_m | *_kN | *_ms2 | *_deg | *_permille | *_min | *_points | *_per_week | *_lph_engine | *_per_km) continue ;;
        driver | id | line_id | line_hash | stock_id | stock_hash | mode | status | ref_kind | policy_hash | options) continue ;;
        esac
        n=$((n + 1))
        grep '^|' docs/formats.md | grep -qF "\`$col\`" || fail "$f.csv: column '$col' has no unit in its name nor in docs/formats.md"
    done
done
# read back: the plan as a script, the trace by plot --trace, the log by compare (above)
lsan_ignore_fontconfig
n=$((n + 1))
"$E" run --line test-stop --stock 592 --script "$T/plan.csv" >/dev/null || fail "the plan written does not run as a script"
n=$((n + 1))
"$E" plot --line test-stop --stock 592 --trace "$T/t.csv" --out "$T/t.svg" >/dev/null && [ -s "$T/t.svg" ] || fail "plot --trace of the trace written"

[ "$fails" = 0 ] && echo "outconv.sh: $n cases passed" || { echo "outconv.sh: $fails of $n cases failed" >&2; exit 1; }
