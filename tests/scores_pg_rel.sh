#!/bin/sh
# The score store on a real PostgreSQL server (issue 19), which this test starts itself
# (tests/sh/pg_cluster.sh: initdb + pg_ctl on a Unix socket in a temporary directory, as
# the user postgres when run as root) and stops on exit.  No server binaries: it fails.
# Release only (_rel): 15 s at load 3, ~56 s at load 13 (400 runs, a connection each).
#   1. the store's shell flow (tests/scores.sh) on the server;
#   2. the same runs on both back-ends (a laptop's SQLite store imported into the server):
#      every read command's output byte for byte the same, the content hash too; import
#      idempotent; the same writes (rename-driver, rescore, delete) on both, the same
#      listings; the laptop with its past judgements imported anew: the same hash;
#   3. three writers × 100 runs at once into an empty database (they race to make the schema
#      too): all 300 there, `scores check` clean;
#   4. a writer killed with -9 mid-run: nothing half-written, every printed run stored;
#   5. the server down: the run is kept pending, and recorded once the server is back;
#   6. a run the server refuses half way: nothing of it stored, pending, recorded later;
#   7. a trainer's role without the right to make tables: no refused statement at its openings.
set -u
. tests/sh/lib.sh
. tests/sh/pg_cluster.sh
export XDG_DATA_HOME="$T/data" # the pending fallback directory: this test's own
pg_start || { echo "scores_pg.sh: cannot start a PostgreSQL server" >&2; exit 1; }

# ---- 1. the store's flow on the server
FLOW=$(pg_newdb flow) || fail "createdb flow"
SCORES_DB="$FLOW" ECODRIVE="$E" sh tests/scores.sh >"$T/flow.log" 2>&1 || fail "tests/scores.sh on the server: $(tail -5 "$T/flow.log")"

# ---- 2. the same runs on both back-ends
LAP="$T/laptop.db"
rec() { "$E" run --db "$LAP" "$@" >/dev/null 2>"$T/rec.err" || fail "run $*: $(cat "$T/rec.err")"; }
rec --line demo --driver-model coast --driver "Ana"
rec --line demo --driver-model flatout --driver "Bea"
rec --line demo --driver-model coast --vt 0.8 --driver "Ana"
rec --line demo --driver-model coast --vt 0.9 --driver "Çelik O'Brien"
rec --line demo --driver-model coast --vt 0.85 --driver "Núñez"
rec --line test-stop --driver-model coast --driver "Ana"
rec --line test-stop --driver-model flatout --driver "Bea"
SRV=$(pg_newdb same) || fail "createdb same"
expect_rc 0 "$E" scores import "$LAP" --db "$SRV"
has "imported 7 runs"
expect_rc 0 "$E" scores import "$LAP" --db "$SRV"
has "imported 0 runs"
has "7 already present"
ida=$("$E" scores history --driver Ana --line demo --db "$LAP" --json | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
idb=$("$E" scores history --driver Bea --line demo --db "$LAP" --json | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
same() { # the command's stdout, stderr and exit code on the laptop's file and on the server
    "$E" "$@" --db "$LAP" >"$T/lite.out" 2>"$T/lite.err"
    r1=$?
    "$E" "$@" --db "$SRV" >"$T/srv.out" 2>"$T/srv.err"
    r2=$?
    n=$((n + 1))
    if [ "$r1" != "$r2" ] || ! cmp -s "$T/lite.out" "$T/srv.out" || ! cmp -s "$T/lite.err" "$T/srv.err"; then
        fail "$* differs between SQLite ($r1) and PostgreSQL ($r2): $(diff "$T/lite.out" "$T/srv.out" | head -5) $(head -c 300 "$T/srv.err")"
    fi
    [ -s "$T/lite.out" ] || fail "$*: no output"
}
compare_all() { # the listings, then run $1 shown and diffed with run $2
    compare_lists
    same scores show "$1"
    same scores show "$(echo "$2" | cut -c1-8)"
    same scores diff "$1" "$2"
}
compare_lists() {
    same scores leaderboard --line demo
    same scores leaderboard --line test-stop --json
    same scores history --driver Ana
    same scores history --driver "Çelik O'Brien" --json
    same scores report --line demo
    same scores report --line demo --csv
    same scores report --line test-stop --json --since 2000-01-01 --until 2100-01-01
    same scores export
    same scores export --csv --driver Ana
    same scores check
    same scores hash
}
compare_all "$ida" "$idb"
[ -n "$ida" ] && [ -n "$idb" ] || fail "no run ids from history"
# the same writes on both (a stricter policy: past judgements kept), then the same again
printf '[score]\nbase = 90\n' >"$T/strict.ini"
for db in "$LAP" "$SRV"; do
    "$E" scores rename-driver "Bea" "Beatriz" --db "$db" >/dev/null 2>&1 || fail "rename-driver on $db"
    "$E" scores rescore --policy "$T/strict.ini" --line demo --db "$db" >"$T/rescore.out" 2>&1 || fail "rescore on $db"
    grep -q "rescored [1-9]" "$T/rescore.out" || fail "rescore on $db: $(cat "$T/rescore.out")"
    "$E" scores delete "$idb" --db "$db" >/dev/null 2>&1 || fail "delete on $db"
done
same scores export
same scores leaderboard --line demo
same scores report --line demo --csv
same scores history --driver Beatriz
# a class of trainees on both (issue 27): the same counts (a server's INSERTs are pipelined: counted
# after), listings and class views
for db in "$LAP" "$SRV"; do
    "$E" scores class add Morning Ana Beatriz --db "$db" >"$T/class.out" 2>&1 || fail "class add on $db"
    grep -q "2 drivers added, 0 already" "$T/class.out" || fail "class add on $db: $(cat "$T/class.out")"
done
same scores class add Morning Ana
same scores class list
same scores leaderboard --line demo --class Morning --json
same scores report --line demo --class Morning
same scores history --class Morning
same scores class remove Morning Ana
# (the hash differs: a past judgement keeps when it was replaced, a rescore's own time)
# the laptop, now with past judgements (rescore), a renamed driver and a run deleted, into a new
# server database: the same content hash
SRV2=$(pg_newdb again) || fail "createdb again"
expect_rc 0 "$E" scores import "$LAP" --db "$SRV2"
has "imported 6 runs"
"$E" scores hash --db "$SRV2" >"$T/h2" 2>&1
"$E" scores hash --db "$LAP" >"$T/h1" 2>&1
cmp -s "$T/h1" "$T/h2" || fail "laptop with judgements imported: hash $(cat "$T/h2"), the laptop's $(cat "$T/h1")"

# the URI forms: postgres:// and $ECODRIVE_DB
"$E" scores hash --db "$SRV" >"$T/h1" 2>&1
"$E" scores hash --db "$(echo "$SRV" | sed 's|^postgresql://|postgres://|')" >"$T/h2" 2>&1 || fail "postgres:// URI"
ECODRIVE_DB="$SRV" "$E" scores hash >"$T/h3" 2>&1 || fail "\$ECODRIVE_DB URI"
cmp -s "$T/h1" "$T/h2" && cmp -s "$T/h1" "$T/h3" || fail "hash by URI forms: $(cat "$T/h1" "$T/h2" "$T/h3")"

# ---- 3. three writers × 100 runs at once
{ echo "line,stock,script,driver_model,vt,coast_below,brake_rate,dx"; k=0; while [ $k -lt 100 ]; do
    echo "demo,592,,coast,,,,0.5"; k=$((k + 1)); done; } >"$T/jobs100.csv"
CON=$(pg_newdb concurrent) || fail "createdb concurrent"
# (an empty database: the three also race to make the schema, one at a time under its lock)
for w in 1 2 3; do
    "$E" batch "$T/jobs100.csv" --jobs 1 --driver "Writer $w" --db "$CON" >"$T/w$w.out" 2>"$T/w$w.err" &
    eval "pid$w=\$!"
done
for w in 1 2 3; do
    eval "wait \$pid$w" || fail "writer $w: exit $?: $(head -c 300 "$T/w$w.err")"
done
expect_rc 0 "$E" scores check --db "$CON"
has "ok: 300 runs"
"$E" scores export --csv --db "$CON" >"$T/con.csv"
for w in 1 2 3; do
    c=$(grep -c "^Writer $w," "$T/con.csv")
    [ "$c" = 100 ] || fail "writer $w: $c runs stored, 100 wanted"
    for id in $(sed -n 's/.*"run_id":"\([0-9a-f]*\)".*/\1/p' "$T/w$w.out"); do
        grep -q "$id" "$T/con.csv" || { fail "writer $w: run $id printed but not stored"; break; }
    done
done
# the 300 runs read back by a server's walk, 256 runs a batch (scores/store.c): the report and
# the export of the server byte for byte those of its copy in a file (across a batch's end)
expect_rc 0 "$E" scores export --to "$T/con.db" --db "$CON"
for c in "report --line demo" "report --line demo --csv" "export" "history --driver Writer_2"; do
    set -- $c
    [ "$c" = "history --driver Writer_2" ] && set -- history --driver "Writer 2"
    SOURCE_DATE_EPOCH=1798153265 "$E" scores "$@" --db "$CON" >"$T/c1" 2>&1
    SOURCE_DATE_EPOCH=1798153265 "$E" scores "$@" --db "$T/con.db" >"$T/c2" 2>&1
    cmp -s "$T/c1" "$T/c2" || fail "scores $c: the server's and its copy's differ: $(diff "$T/c1" "$T/c2" | head -4)"
    [ -s "$T/c1" ] || fail "scores $c: no output"
done

# ---- 4. a writer killed with -9 mid-run
{ echo "line,stock,script,driver_model,vt,coast_below,brake_rate,dx"; k=0; while [ $k -lt 400 ]; do
    echo "demo,592,,coast,,,,0.1"; k=$((k + 1)); done; } >"$T/long.csv"
KIL=$(pg_newdb killed) || fail "createdb killed"
"$E" scores check --db "$KIL" >/dev/null 2>&1
: >"$T/k.out"
"$E" batch "$T/long.csv" --jobs 1 --driver K --db "$KIL" >"$T/k.out" 2>/dev/null &
pid=$!
i=0
while [ "$(wc -l <"$T/k.out")" -lt 5 ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
kill -KILL $pid 2>/dev/null
wait $pid 2>/dev/null
nk=$(wc -l <"$T/k.out")
[ "$nk" -lt 400 ] || fail "killed writer: it had finished (400 runs) before the kill"
expect_rc 0 "$E" scores check --db "$KIL"
"$E" scores export --db "$KIL" >"$T/k.jsonl" 2>/dev/null
for id in $(sed -n 's/.*"run_id":"\([0-9a-f]*\)".*/\1/p' "$T/k.out"); do
    grep -q "$id" "$T/k.jsonl" || fail "killed writer: run $id printed but not stored"
done
ns=$(grep -o '"id":"' "$T/k.jsonl" | wc -l)
[ "$ns" -ge "$nk" ] && [ "$ns" -le $((nk + 1)) ] || fail "killed writer: $ns runs stored, $nk printed"
echo "# killed writer: $nk runs printed, $ns stored, check clean"

# ---- 5. the server down during a run: kept pending, recorded when it is back
PEN=$(pg_newdb pending) || fail "createdb pending"
"$E" scores check --db "$PEN" >/dev/null 2>&1
pg_down
expect_rc 3 "$E" run --line demo --driver-model coast --driver "Pat" --db "$PEN"
has "pending"
[ "$(ls "$XDG_DATA_HOME/ecodrive/pending/" 2>/dev/null | wc -l)" = 1 ] || fail "server down: no pending file"
# (a URI with a password: named without it, in the message and in the pending file)
SECRET=$(echo "$PEN" | sed 's|^postgresql://ecodrive@|postgresql://ecodrive:s3cret@|')
expect_rc 1 "$E" scores leaderboard --line demo --db "$SECRET"
grep -q "^$PEN: cannot reach the score store's server" "$T/err" || fail "server down: $(cat "$T/err")"
[ "$(wc -l <"$T/err")" = 1 ] || fail "server down: the message is not one line: $(cat "$T/err")"
grep -rq s3cret "$T/err" "$XDG_DATA_HOME/ecodrive/pending/" && fail "the password shows"
pg_up || fail "the server did not start again"
expect_rc 0 "$E" scores history --driver "Pat" --db "$PEN"
has "History of Pat — 1 run"
grep -q "recorded 1 pending run" "$T/err" || fail "server back: no notice of the pending run: $(cat "$T/err")"
[ "$(ls "$XDG_DATA_HOME/ecodrive/pending/" | wc -l)" = 0 ] || fail "server back: the pending file is still there"
# a batch whose server goes away in the middle: what it could not record is pending, then stored.
# The batch writes into a FIFO read only after the server is down, so it stops (the pipe full,
# ~48 of its 100 lines) with jobs still to run: no race with how fast a job is (the store is
# opened once per batch, issue 30: 40 jobs used to outlast the server's stop only by taking
# a connection each).
mkfifo "$T/q.fifo"
"$E" batch "$T/jobs100.csv" --jobs 1 --driver Q --db "$PEN" >"$T/q.fifo" 2>"$T/q.err" &
pid=$!
exec 3<"$T/q.fifo"
head -n 3 <&3 >"$T/q.out"
pg_down
cat <&3 >>"$T/q.out"
exec 3<&-
wait $pid
rc=$?
[ "$rc" = 3 ] || fail "batch with the server gone: exit $rc, 3 wanted"
np=$(ls "$XDG_DATA_HOME/ecodrive/pending/" | wc -l)
[ "$np" -ge 1 ] || fail "batch with the server gone: nothing pending"
pg_up || fail "the server did not start again"
expect_rc 0 "$E" scores check --db "$PEN"
has "ok: $((100 + 1)) runs"
[ "$(ls "$XDG_DATA_HOME/ecodrive/pending/" | wc -l)" = 0 ] || fail "server back: pending files left"
echo "# server gone in a batch: $np runs kept pending, all recorded after the restart"

# ---- 6. a run the server refuses half way (a constraint on its last timing point): nothing of
# it stored, kept pending; recorded once the server takes it
REF=$(pg_newdb refused) || fail "createdb refused"
"$E" scores check --db "$REF" >/dev/null 2>&1
refuse() { pg_as "$PG_BIN/psql" -q -h "$PG_DIR" -U ecodrive -d refused -c "$1" >/dev/null || fail "psql: $1"; }
refuse "ALTER TABLE timing ADD CONSTRAINT no_terminus CHECK (station <> 'Puerto de Ensayo')"
expect_rc 3 "$E" run --line demo --driver-model coast --driver "Rui" --db "$REF"
grep -q 'no_terminus' "$T/err" || fail "refused run: the server's reason not given: $(cat "$T/err")"
expect_rc 0 "$E" scores check --db "$REF"
has "ok: 0 runs, 0 timing points, 0 events"
refuse "ALTER TABLE timing DROP CONSTRAINT no_terminus"
expect_rc 0 "$E" scores check --db "$REF"
has "ok: 1 runs, 3 timing points"
grep -q "recorded 1 pending run" "$T/err" || fail "refused run: not recorded after: $(cat "$T/err")"

# ---- 7. a trainer's role that may read and write the rows but not make tables (PostgreSQL 15's
# default on the public schema for a role that does not own it), on a depot made before the
# names mark (its table dropped): each opening reads the names again, and asks the server
# nothing it is refused (no error in the server's log), the hash in one snapshot too
DEP=$(pg_newdb dml) || fail "createdb dml"
"$E" run --line demo --driver-model coast --driver "Ana" --db "$DEP" >/dev/null 2>&1 || fail "dml: the owner's run"
dml() { pg_as "$PG_BIN/psql" -q -h "$PG_DIR" -U ecodrive -d dml -c "$1" >/dev/null || fail "psql: $1"; }
dml "DROP TABLE store_marks"
dml "CREATE ROLE trainer LOGIN"
dml "GRANT SELECT, INSERT, UPDATE, DELETE ON ALL TABLES IN SCHEMA public TO trainer"
TR="postgresql://trainer@/dml?host=$PG_DIR"
before=$(grep -c ERROR "$PG_DIR/log")
for k in 1 2; do
    expect_rc 0 "$E" scores leaderboard --line demo --db "$TR"
    has "Ana"
done
expect_rc 0 "$E" scores hash --db "$TR"
h_tr=$(cat "$T/out")
expect_rc 0 "$E" scores hash --db "$DEP"
[ "$(cat "$T/out")" = "$h_tr" ] || fail "dml: the trainer's hash $h_tr is not the owner's $(cat "$T/out")"
after=$(grep -c ERROR "$PG_DIR/log")
[ "$after" = "$before" ] || fail "dml: the trainer's openings left errors in the server's log: $(grep ERROR "$PG_DIR/log" | tail -3)"

[ "$fails" = 0 ] || { echo "scores_pg_rel.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_pg_rel.sh: ok"
