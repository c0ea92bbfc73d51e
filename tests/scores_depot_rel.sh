#!/bin/sh
# Issue 27, finding 9: depot <-> laptop.  A laptop's store (real runs) copied to a PostgreSQL
# depot (`scores export --to postgresql://…`), back into a new SQLite file (`--to FILE.db`), and
# imported from the server (`scores import postgresql://…`): `scores hash` equal at every step;
# an existing file or a server store with runs is refused and left as it was; an unreachable
# server leaves no file behind.  (Before: `import postgresql://…` "cannot open" and an empty
# file; no --to.)  The store's classes of trainees go with the copy.  The hash against its
# definition, computed by another program (tests/sh/store_hash.py).
set -u
. tests/sh/lib.sh
. tests/sh/pg_cluster.sh
pg_start || { echo "FAIL: cannot start a PostgreSQL server" >&2; exit 1; }
DB="$T/laptop.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ana --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Bea --json --db "$DB"
gone=$(jq -r .run_id "$T/out")
expect_rc 0 "$E" scores delete "$gone" --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Bea --db "$DB"
expect_rc 0 "$E" scores class add week Ana Bea --db "$DB"
h0=$("$E" scores hash --db "$DB")
expect_rc 0 "$E" scores export --to "$PG_URI" --db "$DB"
has "copied 2 runs into postgresql://"
# the restored depot's statistics gathered at once (a report of 10^5 runs just restored: 37.7 s
# without them, 5.4 s with them)
an=$(pg_as "$PG_BIN/psql" -tA -d "$PG_URI" -c "SELECT count(*) FROM pg_stat_user_tables WHERE relname IN ('runs', 'timing', 'events') AND last_analyze IS NOT NULL")
[ "$an" = 3 ] || fail "export --to a server: its tables not analysed ($an of 3)"
h1=$("$E" scores hash --db "$PG_URI")
expect_rc 0 "$E" scores export --to "$T/back.db" --db "$PG_URI"
h2=$("$E" scores hash --db "$T/back.db")
mkdir "$T/tmp"
before=$(ls /tmp | grep -c ecodrive-import-)
export TMPDIR="$T/tmp" # every scratch file of the commands below
expect_rc 0 "$E" scores import "$PG_URI" --db "$T/trainer.db"
has "imported 2 runs from postgresql://"
# the server's copy, with the -wal and -shm SQLite made beside it, is gone (before: a directory
# /tmp/ecodrive-import-XXXXXX with server.db-wal and server.db-shm was left at every import)
[ -z "$(ls -A "$T/tmp")" ] || fail "an import from the server left files in \$TMPDIR: $(ls -AR "$T/tmp")"
[ "$(ls /tmp | grep -c ecodrive-import-)" = "$before" ] || fail "an import from the server left a directory in /tmp"
h3=$("$E" scores hash --db "$T/trainer.db")
echo "# hashes: laptop $h0, depot $h1, back $h2, imported from the depot $h3"
[ "$h0" = "$h1" ] && [ "$h1" = "$h2" ] && [ "$h2" = "$h3" ] || fail "hashes differ: $h0 $h1 $h2 $h3"
expect_rc 0 "$E" scores check --db "$T/back.db"
# the classes of trainees go with the copy, to the depot and back (before: left behind)
for d in "$PG_URI" "$T/back.db"; do
    expect_rc 0 "$E" scores class list --db "$d"
    has "week (2 drivers)"
done
# the deletion is remembered in the copy too: the laptop's deleted run is not brought back
expect_rc 0 "$E" scores import "$DB" --db "$T/back.db"
has "imported 0 runs from $DB, 2 already present"
expect_rc 1 "$E" scores export --to "$T/back.db" --db "$PG_URI"
grep -q "exists: a copy is written only into a new file" "$T/err" || fail "an existing file: $(cat "$T/err")"
[ "$("$E" scores hash --db "$T/back.db")" = "$h2" ] || fail "the existing file changed"
expect_rc 1 "$E" scores export --to "$PG_URI" --db "$DB"
grep -q "holds 2 runs already" "$T/err" || fail "a server store with runs: $(cat "$T/err")"
[ "$("$E" scores hash --db "$PG_URI")" = "$h1" ] || fail "the depot changed"
expect_rc 1 "$E" scores import "postgresql:///nosuch?host=$T/nosocket" --db "$T/trainer.db"
grep -q "cannot reach the score store's server" "$T/err" || fail "unreachable server: $(cat "$T/err")"
[ -z "$(ls -A "$T/tmp")" ] || fail "a failed import left a temporary directory: $(ls -A "$T/tmp")"
ls "$T" | grep -q "nosuch\|postgresql" && fail "a failed open left a file: $(ls "$T")"
[ "$("$E" scores hash --db "$T/trainer.db")" = "$h3" ] || fail "the trainer's store changed"
# a copy onto a depot store already opened (so marked: every driver name in its normal form)
# takes the mark away: the names come as they were, from a laptop read read-only whose name
# lost its form by hand, and the depot's next opening gives them their form
cp "$DB" "$T/ro.db"
sqlite3 "$T/ro.db" "DROP TABLE IF EXISTS store_marks; UPDATE runs SET driver = 'Bea ' WHERE driver = 'Bea'" || fail "sqlite3"
chmod 444 "$T/ro.db"
MK=$(pg_newdb marked) || fail "createdb marked"
expect_rc 0 "$E" scores check --db "$MK"
marks() { pg_as "$PG_BIN/psql" -tA -h "$PG_DIR" -U ecodrive -d marked -c "SELECT count(*) FROM store_marks"; }
[ "$(marks)" = 1 ] || fail "an opened depot store is not marked: $(marks)"
expect_rc 0 "$E" scores export --to "$MK" --db "$T/ro.db"
[ "$(marks)" = 0 ] || fail "the copy kept the depot's mark: $(marks)"
expect_rc 0 "$E" scores history --driver Bea --db "$MK"
has "— 1 run"
[ "$(marks)" = 1 ] || fail "the depot not marked again: $(marks)"
# the hash against its definition (docs/store.md) computed by another program, Python's sqlite3 and
# xxhsum (tests/sh/store_hash.py): the laptop's, and a store with past judgements (a rescore), an
# advice row, a NULL, a run whose id is no hex digit and a timing row of no run
indep() { # DB: ecodrive's hash and the other program's, equal
    a=$("$E" scores hash --db "$1") || fail "scores hash $1"
    b=$(python3 tests/sh/store_hash.py "$1") || fail "store_hash.py $1"
    [ -n "$a" ] && [ "$a" = "$b" ] || fail "scores hash of $1: ecodrive $a, its definition $b"
}
indep "$DB"
cp "$DB" "$T/rich.db"
printf '[score]\nbase = 90\n' >"$T/strict.ini"
expect_rc 0 "$E" scores rescore --policy "$T/strict.ini" --line demo --db "$T/rich.db"
sqlite3 "$T/rich.db" "PRAGMA foreign_keys=OFF;
    INSERT INTO advice SELECT id, 'mtnk9', x'0000000010270000000102' FROM runs LIMIT 1;
    UPDATE runs SET cost = NULL WHERE driver = 'Ana';
    INSERT INTO timing SELECT 'zz', idx, station, km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m FROM timing LIMIT 1;
    UPDATE events SET run_id = ':' WHERE run_id = (SELECT id FROM runs WHERE driver = 'Bea');
    UPDATE timing SET run_id = ':' WHERE run_id = (SELECT id FROM runs WHERE driver = 'Bea');
    UPDATE runs SET id = ':' WHERE driver = 'Bea'" || fail "sqlite3 rich.db"
[ "$(sqlite3 "$T/rich.db" 'SELECT count(*) FROM judgements')" -gt 0 ] || fail "rich.db: no past judgement"
indep "$T/rich.db"

[ "$fails" = 0 ] || exit 1
echo "scores_depot_rel: ok"
