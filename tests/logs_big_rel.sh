#!/bin/sh
# A measured log of 10⁷ rows (issue 7): compare, diagnose and fit run in bounded memory
# and show progress.  The log is made at run time: a 10 Hz recorder left on for 11.6 days
# on tests/lines/wb-line, the train parked for days at each end and two hours at the second
# stop, with one run between (tests/data/wb-tunnel.csv interpolated to 10 Hz; see
# write_big_log in tests/test_workbench.c).  Each command runs under `ulimit -v` of
# 150 MB (the whole log in memory took 630 MB); the figures must be those of the 1 Hz log
# (README, Model workbench: tunnel T_f 2, speed RMSE 3.90 → 0.44 km/h).  Release only.
. tests/sh/lib.sh
G=$(dirname "$E")/tests/test_workbench
L="--line tests/lines/wb-line --stock tests/stock/r1/592"
LIMIT_KB=150000
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -x "$G" ] || fail "$G not built (make $G)"

start=$(date +%s)
"$G" --write-big-log tests/data/wb-tunnel.csv "$T/big.csv" 10000000 || fail "cannot write the big log"
[ "$(grep -vc '^#' "$T/big.csv")" -eq 10000001 ] || fail "the big log has not 10⁷ rows"

# run CMD... under the memory limit; the peak RSS from /usr/bin/time when there is one
limited() {
    name=$1
    shift
    if [ -x /usr/bin/time ]; then
        (ulimit -v $LIMIT_KB && exec /usr/bin/time -f "%M" -o "$T/$name.rss" "$@") >"$T/$name.out" 2>"$T/$name.err"
    else
        (ulimit -v $LIMIT_KB && exec "$@") >"$T/$name.out" 2>"$T/$name.err"
    fi
    rc=$?
    [ $rc -eq 0 ] || { cat "$T/$name.err" >&2; fail "$name exits $rc under ulimit -v $LIMIT_KB"; }
    [ -s "$T/$name.rss" ] && echo "  $name: peak RSS $(cat "$T/$name.rss") KB"
}

limited compare "$E" compare "$T/big.csv" $L --json
grep -qx "$T/big.csv: 3000000 rows…" "$T/compare.err" || fail "compare: no progress line (stderr: $(head -3 "$T/compare.err"))"
[ "$(grep -c ' rows…$' "$T/compare.err")" -eq 10 ] || fail "compare: not one progress line per 10⁶ rows"
grep -q "^$T/big.csv: 10000000 rows read, [0-9]* samples kept" "$T/compare.err" || fail "compare: no summary of what was kept"
j=$(cat "$T/compare.out")
num() { printf '%s' "$j" | grep -o "\"$1\":[^,}]*" | head -1 | cut -d: -f2; }
rmse=$(num speed_rmse_kmh) terr=$(num time_error_pct) kept=$(num samples_kept) rows=$(num rows)
echo "  compare: $rows rows, $kept samples kept, speed RMSE $rmse km/h, time error $terr %"
[ "$rows" = 10000000 ] || fail "compare: rows $rows"
awk -v k="$kept" 'BEGIN { exit !(k > 1000 && k < 20000) }' || fail "compare: $kept samples kept"
awk -v r="$rmse" -v t="$terr" 'BEGIN { exit !(r > 3.5 && r < 4.3 && t > -2.6 && t < -1.7) }' \
    || fail "compare: RMSE $rmse km/h, time $terr % are not the 1 Hz log's (3.90, -2.14 %)"
printf '%s' "$j" | grep -q '"sections":\[{[^]]*}\(,{[^]]*}\)\{4\}\]' || fail "compare: not five sections"

limited diagnose "$E" diagnose "$T/big.csv" $L --json
grep -q '"verdict":"tunnel"' "$T/diagnose.out" || fail "diagnose: $(cut -c1-200 "$T/diagnose.out")"

limited fit "$E" fit "$T/big.csv" $L --effect tunnel --json
f=$(sed "s/.*\"params\":{\"factor\":\([0-9.]*\).*/\1/" "$T/fit.out")
after=$(sed 's/.*"after":{"speed_rmse_kmh":\([0-9.]*\).*/\1/' "$T/fit.out")
echo "  fit: tunnel factor $f, speed RMSE after $after km/h"
awk -v f="$f" -v a="$after" 'BEGIN { exit !(f > 1.8 && f < 2.2 && a < 0.6) }' || fail "fit: factor $f, after $after km/h"

echo "logs_big_rel.sh: ok ($(($(date +%s) - start)) s)"
