#!/bin/sh
# ecodrive batch and frontier (issue 16), release and ASan: the bad-jobs catalogue (each job
# FILE:LINE and the others still run), every job's line equal to `run --json` of the same job to
# the last digit, --rows, --driver/--db recording every run (also when killed), the frontier's
# points on time at their allowance.
. tests/sh/lib.sh

cp tests/data/vc-fixed.csv "$T/vc.csv"
# a demo script: notch 6 to km 3, coast, brake into the end
printf '# line = demo\nkm,notch\n0,6\n3,0\n17,-2\n' >"$T/demo.csv"
J="$T/jobs.csv"
cat >"$J" <<JOBS
line,stock,script,driver_model,vt,coast_below,brake_rate,dx
demo,592,,coast,,,,
demo,592,$T/demo.csv,,,,,
demo,592,,flatout,,,0.5,
# a comment line is not a job
demo,592,,coast,0.8,0.7,0.4,0.05
demo,592,$T/nope.csv,,,,,
demo,592,$T/demo.csv,coast,,,,
demo,592,,bogus,,,,
nowhere,592,,coast,,,,
demo,592,,coast,1.5,,,
demo,592,,,,,,
,,,flatout,,,,
demo,592,$T/vc.csv,,,,,
JOBS
expect_rc 1 "$E" batch "$J" --jobs 2
[ "$(wc -l <"$T/out")" = 12 ] || fail "12 jobs, $(wc -l <"$T/out") lines"
i=0
while read -r l; do
    i=$((i + 1))
    case "$l" in "{\"job\":$i,\"error\":"*) ;; *) fail "line $i is not job $i: $(echo "$l" | head -c 80)" ;; esac
done <"$T/out"
cp "$T/out" "$T/all.out"
cp "$T/err" "$T/all.err"
# a job that did not run: each of its keys, null, is one of the run --json object's (one list
# of them, run_job.c, that the batch's error line and the run object share)
good=$(sed -n 1p "$T/all.out" | jq -r 'keys_unsorted | join(" ")')
bad=$(sed -n 5p "$T/all.out" | jq -r 'del(.job, .error) | keys_unsorted | join(" ")')
[ -n "$bad" ] || fail "job 5 (bad) has no run keys"
for k in $bad; do case " $good " in *" $k "*) ;; *) fail "job 5's key $k is not a run --json key" ;; esac; done
[ "$(sed -n 5p "$T/all.out" | jq '[del(.job, .error)[] | select(. != null)] | length')" = 0 ] \
    || fail "job 5 (bad): a run key is not null"
for want in \
    "$J:7: script $T/nope.csv: cannot open: No such file or directory" \
    "$J:8: both script and driver_model: give one of them" \
    "$J:9: driver_model: unknown driver model 'bogus' (known: flatout, coast)" \
    "$J:10: line 'nowhere' not found: not a directory, nor lines/nowhere in ., $PWD, /usr/local/share/ecodrive; known lines: $(ls lines | tr '\n' ' ' | sed 's/ $//')" \
    "$J:11: column 'vt' = '1.5': expected a number in 0.1 … 1" \
    "$J:12: neither script nor driver_model: give one of them" \
    "$T/vc.csv:2: recorded for line 'valencia-cuenca', not 'demo' as given"; do
    grep -qxF -- "$want" "$T/all.err" || fail "stderr lacks: $want"
    grep -qF -- "\"error\":\"$want\"" "$T/all.out" || fail "no job's error is: $want"
done
[ "$(grep -c '"error":null' "$T/all.out")" = 5 ] || fail "5 good jobs ran: $(grep -c '"error":null' "$T/all.out")"

# every good job exactly as `run --json` prints it (policy and plan the same)
same() { # JOB RUN-ARGS…
    j=$1; shift
    "$E" run --json "$@" >"$T/run.json" || { fail "job $j: run $*"; return; }
    sed -n "s/^{\"job\":$j,\"error\":null,/{/p" "$T/all.out" >"$T/job.json"
    cmp -s "$T/run.json" "$T/job.json" || fail "job $j differs from run $*: $(cmp "$T/run.json" "$T/job.json")"
}
same 1 --line demo --stock 592 --driver-model coast
same 2 --line demo --stock 592 --script "$T/demo.csv"
same 3 --line demo --stock 592 --driver-model flatout --brake-rate 0.5
same 4 --line demo --stock 592 --driver-model coast --vt 0.8 --coast-below 0.7 --brake-rate 0.4 --dx 0.05
same 11 --driver-model flatout
# a batch of the same job many times on one thread (the simulation reused): every line the same
{ echo "line,stock,script,driver_model,vt,coast_below,brake_rate,dx"; for k in 1 2 3 4 5 6; do
    echo "demo,592,$T/demo.csv,,,,,"; echo "demo,592,,coast,0.8,0.7,0.4,0.05"; done; } >"$T/rep.csv"
expect_rc 0 "$E" batch "$T/rep.csv" --jobs 1
[ "$(sed 's/^{"job":[0-9]*,//' "$T/out" | sort -u | wc -l)" = 2 ] || fail "repeated jobs on one thread differ"

# --rows: the same lines as the whole batch
expect_rc 0 "$E" batch "$J" --rows 2-4
[ "$(wc -l <"$T/out")" = 3 ] || fail "--rows 2-4: $(wc -l <"$T/out") lines"
sed -n 2,4p "$T/all.out" | cmp -s - "$T/out" || fail "--rows 2-4 differs from the whole batch's jobs 2-4"
expect_rc 1 "$E" batch "$J" --rows 5-
[ "$(head -c 17 "$T/out")" = '{"job":5,"error":' ] || fail "--rows 5-: the first line is not job 5"
expect_rc 2 "$E" batch "$J" --rows 3-2
expect_rc 2 "$E" batch "$J" --jobs 0
expect_rc 2 "$E" batch "$J" --db "$T/x.db"
expect_rc 2 "$E" batch

# files no job can be read from
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate\ndemo,592,,coast,,,\n' >"$T/mc.csv"
expect "missing column" "$T/mc.csv:1: missing column 'dx' in the header" "$E" batch "$T/mc.csv"
: >"$T/empty.csv"
expect "empty file" "$T/empty.csv:1: empty file: no header row" "$E" batch "$T/empty.csv"
expect "no such file" "$T/none.csv: cannot open: No such file or directory" "$E" batch "$T/none.csv"
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\ndemo,592,,coast\ndemo,592,,flatout,,,,\n' >"$T/short.csv"
expect_rc 1 "$E" batch "$T/short.csv"
grep -qF "$T/short.csv:2: expected 8 fields as in the header, found 4" "$T/err" || fail "short row: $(cat "$T/err")"
grep -qF '{"job":2,"error":null' "$T/out" || fail "short row: the next job did not run"

# --driver --db: every run recorded, one per job; a printed run is in the store
expect_rc 0 "$E" batch "$T/rep.csv" --driver "Batch Tester" --db "$T/s.db"
[ "$(grep -c '"run_id":"' "$T/out")" = 12 ] || fail "--driver: 12 run ids"
"$E" scores export --db "$T/s.db" >"$T/exp.jsonl" || fail "scores export"
nrec=$(grep -o '"driver":"Batch Tester"' "$T/exp.jsonl" | wc -l)
[ "$nrec" = 12 ] || fail "--driver: $nrec runs stored, 12 wanted"
for id in $(sed 's/.*"run_id":"\([0-9a-f]*\)".*/\1/' "$T/out"); do
    grep -q "$id" "$T/exp.jsonl" || fail "run $id printed but not stored"
done
# one store for the whole batch (issue 30): a run kept pending (its store's directory missing)
# is recorded by the batch's one opening, said once, in the words `run` uses
expect_rc 3 env XDG_DATA_HOME="$T/pxdg" "$E" run --line demo --driver-model coast --driver P --db "$T/later/s.db"
grep -q "^ecodrive run: run [0-9a-f]* is kept pending in $T/pxdg/ecodrive/pending/" "$T/err" \
    || fail "run: not kept pending: $(cat "$T/err")"
mkdir "$T/later"
expect_rc 0 env XDG_DATA_HOME="$T/pxdg" "$E" batch "$T/rep.csv" --jobs 2 --driver P --db "$T/later/s.db"
[ "$(grep -c 'recorded 1 pending run' "$T/err")" = 1 ] && grep -q '^ecodrive batch: job [0-9]*: recorded 1 pending run' "$T/err" \
    || fail "batch: the pending run's notice is not said once: $(cat "$T/err")"
[ "$("$E" scores export --db "$T/later/s.db" | grep -o '"driver":"P"' | wc -l)" = 13 ] || fail "batch: 12 runs + the pending one wanted"
# killed half way: every run printed is stored, the store whole
{ echo "line,stock,script,driver_model,vt,coast_below,brake_rate,dx"; k=0; while [ $k -lt 400 ]; do
    echo "demo,592,,coast,,,,0.05"; k=$((k + 1)); done; } >"$T/long.csv"
"$E" batch "$T/long.csv" --driver K --db "$T/k.db" >"$T/k.out" 2>/dev/null &
pid=$!
sleep 1.5
kill -KILL $pid 2>/dev/null
wait $pid 2>/dev/null
"$E" scores check --db "$T/k.db" >/dev/null 2>&1 || fail "killed batch: scores check fails"
"$E" scores export --db "$T/k.db" >"$T/k.jsonl" 2>/dev/null
for id in $(sed -n 's/.*"run_id":"\([0-9a-f]*\)".*/\1/p' "$T/k.out"); do
    grep -q "$id" "$T/k.jsonl" || fail "killed batch: run $id printed but not stored"
done

# frontier: every point on time at its allowance (time <= its stretched timetable), fuel falling
expect_rc 0 "$E" frontier --line test-stop --stock 592 --from 0 --to 20 --points 3 --json
cp "$T/out" "$T/fr.json"
s0=$(sed 's/.*"scheduled_s":\([0-9.]*\),"points".*/\1/' "$T/fr.json")
[ "$s0" = 780 ] || fail "frontier: test-stop's running time $s0 s, the timetable's is 13 min"
sed 's/{"allowance_pct"/\n&/g' "$T/fr.json" | sed -n 's/.*"allowance_pct":\([-0-9.]*\),"scheduled_s":\([0-9.]*\),"time_s":\([0-9.]*\),"fuel_l":\([0-9.]*\),"on_time":\([a-z]*\).*/\1 \2 \3 \4 \5/p' >"$T/pts"
[ "$(wc -l <"$T/pts")" = 3 ] || fail "frontier: 3 points, $(wc -l <"$T/pts")"
prev=1e9
while read -r a s t f ok; do
    # the running part (13 min less the 1 min dwell) stretched by a %: 60 + 720 (1 + a/100)
    want=$(awk -v a="$a" 'BEGIN { printf "%.6f", 60 + 720 * (1 + a / 100) }')
    awk -v s="$s" -v w="$want" 'BEGIN { exit !(s - w < 1e-6 && w - s < 1e-6) }' || fail "frontier $a %: scheduled $s, want $want"
    [ "$ok" = true ] || fail "frontier $a %: not on time"
    le "$t" "$s" || fail "frontier $a %: plan time $t after its timetable $s"
    lt "$f" "$prev" || fail "frontier $a %: fuel $f not below the tighter point's $prev"
    prev=$f
done <"$T/pts"
lsan_ignore_fontconfig
expect_rc 0 "$E" frontier --line test-stop --stock 592 --points 2 --plot "$T/fr.png"
[ "$(head -c 4 "$T/fr.png" | od -An -c | tr -d ' ')" = '211PNG' ] || fail "frontier --plot: not a PNG"
expect_rc 2 "$E" frontier --line test-stop --from 5 --to 1
expect_rc 2 "$E" frontier --line test-stop --points 1

[ $fails -eq 0 ] && echo "batch.sh: ok" || { echo "batch.sh: $fails failures"; exit 1; }
