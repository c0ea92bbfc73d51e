#!/bin/sh
# Faults while recording a run with `ecodrive run --driver D --db F`:
#   disk full (ulimit -f, SIGXFSZ ignored so writes fail with EFBIG): exit 3, the
#     run kept pending in F.pending/ID.json, the store as it was (content hash);
#   a store in a directory that does not exist: exit 3, kept in
#     $XDG_DATA_HOME/ecodrive/pending/ID.json;
#   a read-only file system (/proc) for the store and the fallback alike: exit 1,
#     the whole record printed on stderr as JSON — saved as F.pending/ID.json it
#     is recorded too;
#   then a normal run: every kept run is in the store, the pending directories are
#     empty and `scores check` passes.
# Also hostile imports through the CLI: `scores hash` is the same before and after.
set -u
. tests/sh/lib.sh
DB="$T/s.db"
export XDG_DATA_HOME="$T/xdg"
njson() { ls "$1" 2>/dev/null | grep -c '\.json$'; }

"$E" run --line demo --driver-model coast --driver ana --db "$DB" >/dev/null || fail "first run"
h0=$("$E" scores hash --db "$DB")
echo "$h0" | grep -Eq '^[0-9a-f]{16}$' || fail "scores hash: '$h0'"

# --- disk full: 24 blocks (12 KiB in dash, 24 KiB in bash) cannot hold the store's
# WAL index (32 KiB) but can hold the pending file (~7 KiB)
( trap '' XFSZ; ulimit -f 24; exec "$E" run --line demo --driver-model coast --driver "Bea Full" --db "$DB" ) \
    >"$T/out" 2>"$T/err"
rc=$?
[ "$rc" = 3 ] || fail "disk full: exit $rc, expected 3: $(cat "$T/err")"
grep -q "the score store could not be written" "$T/err" || fail "disk full: no message: $(cat "$T/err")"
grep -q "is kept pending in $DB.pending/[0-9a-f]*\.json" "$T/err" || fail "disk full: where: $(cat "$T/err")"
grep -q "^pending        run " "$T/out" || fail "disk full: summary does not say pending"
[ "$(njson "$DB.pending")" = 1 ] || fail "disk full: expected one pending file"
sed -n 's/^/  /p' "$T/err"
# the store is as it was (hashing opens it and would drain: look at a copy)
mkdir "$T/copy" && cp "$DB" "$T/copy/s.db"
h1=$(XDG_DATA_HOME="$T/none" "$E" scores hash --db "$T/copy/s.db")
echo "# fault disk full: store before $h0 after $h1"
[ "$h0" = "$h1" ] || fail "disk full: the store changed"

# --- the store's directory does not exist
( "$E" run --line demo --driver-model coast --driver "Cid Nodir" --db "$T/nodir/s.db" ) >"$T/out" 2>"$T/err"
rc=$?
[ "$rc" = 3 ] || fail "missing directory: exit $rc, expected 3: $(cat "$T/err")"
grep -q "is kept pending in $XDG_DATA_HOME/ecodrive/pending/[0-9a-f]*\.json" "$T/err" \
    || fail "missing directory: where: $(cat "$T/err")"
sed -n 's/^/  /p' "$T/err"
[ "$(njson "$XDG_DATA_HOME/ecodrive/pending")" = 1 ] || fail "missing directory: expected one pending file"
# another store does not take it (opening $DB drains only the disk-full run, its own)
"$E" scores check --db "$DB" 2>"$T/err" >/dev/null
grep -q "recorded 1 pending run into $DB" "$T/err" || fail "the disk-full run was not recorded: $(cat "$T/err")"
[ "$(njson "$DB.pending")" = 0 ] || fail "disk full: the pending file is left after recording"
[ "$(njson "$XDG_DATA_HOME/ecodrive/pending")" = 1 ] || fail "another store took the pending run"
mkdir "$T/nodir"
"$E" scores check --db "$T/nodir/s.db" >"$T/out" 2>"$T/err" || fail "check of the new store: $(cat "$T/err")"
grep -q "ok: 1 runs" "$T/out" || fail "the pending run is not in the new store: $(cat "$T/out")"
grep -q "recorded 1 pending run into $T/nodir/s.db" "$T/err" || fail "no message about the pending run"
[ "$(njson "$XDG_DATA_HOME/ecodrive/pending")" = 0 ] || fail "the pending file is left after recording"

# --- a read-only file system for the store and the fallback: the record on stderr
( XDG_DATA_HOME=/proc/ecodrive-test exec "$E" run --line demo --driver-model coast --driver "Dan Ro" \
    --db /proc/ecodrive-test/s.db ) >"$T/out" 2>"$T/err"
rc=$?
[ "$rc" = 1 ] || fail "read-only: exit $rc, expected 1"
grep -q "is NOT stored; its whole record follows" "$T/err" || fail "read-only: no message: $(cat "$T/err")"
grep '^{' "$T/err" >"$T/rec.json"
[ "$(wc -l <"$T/rec.json")" = 1 ] || fail "read-only: no JSON record on stderr"
grep -q '"driver":"Dan Ro"' "$T/rec.json" || fail "read-only: the record lacks the driver"
grep -v '^{' "$T/err" | sed -n 's/^/  /p'
id=$(sed 's/.*"id":"\([0-9a-f]*\)".*/\1/' "$T/rec.json")
cp "$T/rec.json" "$DB.pending/$id.json"     # as the message says

# --- normally again: everything kept is recorded, nothing left pending
"$E" run --line demo --driver-model coast --driver ana --db "$DB" >/dev/null 2>"$T/err" || fail "run after the faults"
grep -q "recorded 1 pending run into $DB" "$T/err" || fail "after: $(cat "$T/err")"
[ "$(njson "$DB.pending")" = 0 ] || fail "after: pending files left"
"$E" scores check --db "$DB" >"$T/out" || fail "check after the faults"
grep -q "^ok: 4 runs" "$T/out" || fail "after: expected 4 runs: $(cat "$T/out")"
for d in "Bea Full" "Dan Ro"; do
    "$E" scores history --driver "$d" --db "$DB" | grep -q "— 1 run" || fail "after: no run of $d"
done

# --- hostile imports through the CLI: the store's hash does not move
h0=$("$E" scores hash --db "$DB")
echo "junk" >"$T/junk.db"
head -c 9000 "$DB" >"$T/trunc.db"
cp "$DB" "$T/same.db"
for f in "$T/junk.db" "$T/trunc.db" "$T/absent.db"; do
    "$E" scores import "$f" --db "$DB" >/dev/null 2>"$T/err" && fail "import of $f succeeded"
    h1=$("$E" scores hash --db "$DB")
    echo "# hostile cli $(basename "$f"): before $h0 after $h1: $(cat "$T/err")"
    [ "$h0" = "$h1" ] || fail "import of $f changed the store"
done
# issue 13: laptop stores written by the older ecodrive with a name that poses as another
# (tests/data/v2-legacy/README.md); opened once with this ecodrive first (its schema and names
# migrated, the posing name kept as it is), then refused naming the run and the code point
for f in hostile-zero-width:U+200B hostile-rlo:U+202E; do
    cp "tests/data/v2-legacy/${f%:*}.db" "$T/${f%:*}.db"
    "$E" scores check --db "$T/${f%:*}.db" >/dev/null || fail "check of ${f%:*}.db"
    "$E" scores import "$T/${f%:*}.db" --db "$DB" >/dev/null 2>"$T/err" && fail "import of ${f%:*}.db succeeded"
    h1=$("$E" scores hash --db "$DB")
    echo "# hostile cli ${f%:*}.db: before $h0 after $h1: $(cat "$T/err")"
    [ "$h0" = "$h1" ] || fail "import of ${f%:*}.db changed the store"
    grep -q "run 2 (in file order, id [0-9a-f]*).*driver: ${f#*:} " "$T/err" || fail "${f%:*}.db: the message names neither run 2 nor ${f#*:}"
done
"$E" scores import "$T/same.db" --db "$DB" >"$T/out" || fail "import of a copy"
grep -q "imported 0 runs.*4 already present" "$T/out" || fail "import of a copy: $(cat "$T/out")"
[ "$("$E" scores hash --db "$DB")" = "$h0" ] || fail "import of a copy changed the store"

# --- issue 18 §7: a command that only reads never makes a store (a mistyped --db) ...
for c in "leaderboard --line demo" "history --driver ana" "export" "check"; do
    out=$("$E" scores $c --db "$T/trainr.db" 2>&1 >/dev/null); rc=$?
    [ "$rc" = 1 ] && [ "$out" = "$T/trainr.db: no such score store" ] || fail "scores $c on a mistyped --db: exit $rc: $out"
done
ls "$T"/trainr.db* >/dev/null 2>&1 && fail "a read-only command created $T/trainr.db"
# ... and reads a store on a full disk: a small tmpfs filled to the last byte (as root; else skipped)
F="$T/full"
mkdir "$F"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=1m tmpfs "$F" 2>/dev/null; then
    trap 'umount "$F" 2>/dev/null; rm -rf "$T"' EXIT
    cp "$DB" "$F/s.db" && cp tests/data/v2-legacy/scores.db "$F/v2.db"
    "$E" scores export --db "$DB" >"$T/export.want"
    dd if=/dev/zero of="$F/fill" bs=4k 2>/dev/null
    [ "$(df -P "$F" | awk 'NR == 2 { print $4 }')" = 0 ] || fail "the tmpfs is not full"
    for c in "leaderboard --line demo" "history --driver ana" "report --line demo" "check" "hash"; do
        XDG_DATA_HOME="$T/none" "$E" scores $c --db "$F/s.db" >"$T/out" 2>"$T/err" || fail "scores $c on a full disk: $(cat "$T/err")"
    done
    [ "$(cat "$T/out")" = "$h0" ] || fail "scores hash on a full disk: $(cat "$T/out"), expected $h0"
    XDG_DATA_HOME="$T/none" "$E" scores export --db "$F/s.db" >"$T/out" 2>"$T/err" || fail "scores export on a full disk: $(cat "$T/err")"
    cmp -s "$T/out" "$T/export.want" || fail "scores export on a full disk differs from the export beside it"
    # an older schema cannot be migrated there: said so
    out=$(XDG_DATA_HOME="$T/none" "$E" scores check --db "$F/v2.db" 2>&1 >/dev/null); rc=$?
    [ "$rc" = 1 ] && echo "$out" | grep -q "^$F/v2.db: score store has schema version 2 and must be migrated to 5 to be read, which needs writing it: it is open read-only (for writing: " \
        || fail "a v2 store on a full disk: exit $rc: $out"
    # a run pending for it cannot be recorded now: read without it, and said so
    # (made by a run on that disk: a pending file edited by hand fails its checksum, issue 28)
    XDG_DATA_HOME="$T/xdgp" "$E" run --line demo --driver-model coast --driver "Fay Full" --db "$F/s.db" >/dev/null 2>"$T/err"
    [ $? = 3 ] || fail "a run on a full disk is not kept pending: $(cat "$T/err")"
    XDG_DATA_HOME="$T/xdgp" "$E" scores check --db "$F/s.db" >"$T/out" 2>"$T/err" || fail "check with a pending run on a full disk: $(cat "$T/err")"
    grep -q "^ok: 4 runs" "$T/out" || fail "full disk, pending: $(cat "$T/out")"
    grep -q "^ecodrive scores: $F/s.db opened read-only (cannot open the score store: disk I/O error): 1 pending run not recorded, not counted$" "$T/err" \
        || fail "full disk, pending: the notice: $(cat "$T/err")"
    [ "$(njson "$T/xdgp/ecodrive/pending")" = 1 ] || fail "full disk: the pending run was lost"
    echo "# full disk (tmpfs 1 MiB, $(df -P "$F" | awk 'NR == 2 { print $4 }') KiB free): leaderboard, history, report, check, hash, export read the store"
    umount "$F"
else
    echo "scores_fault.sh: SKIP the full-disk case: it needs root to mount a tmpfs (uid $(id -u))"
fi

[ "$fails" = 0 ] || { echo "scores_fault.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_fault.sh: ok"
