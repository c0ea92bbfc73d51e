#!/bin/sh
# The whole-store walks of issue 27 (scores report's two workers, scores hash's reader thread)
# when a page of the store is damaged half-way: the command says what it could not read and
# exits 1 (no hang, nothing half-said as a success).  The runs' own page is broken (its b-tree
# page type), so the listing (through the ranking index) goes well and the walk meets it; the
# same store before the damage reports and hashes with exit 0, also beside a writer that holds
# the write lock (the two workers need it for a moment: without it, the walk on one connection).
set -u
. tests/sh/lib.sh
DB="$T/w.db"
for d in Ana Bea Cid; do
    "$E" run --line demo --driver-model coast --driver "$d" --db "$DB" >/dev/null || fail "run $d"
done
"$E" scores report --line demo --db "$DB" >"$T/before" 2>"$T/err" || fail "report before: $(cat "$T/err")"
grep -q "^All drivers (3)" "$T/before" || fail "report before: no class block"
"$E" scores hash --db "$DB" >"$T/h" 2>"$T/err" || fail "hash before: $(cat "$T/err")"
# a writer holding the store's write lock: the report does not wait for it (the walk on one
# connection, the same text)
n=$((n + 1))
printf 'BEGIN IMMEDIATE;\nINSERT INTO classes(class, driver) VALUES (%s, %s);\n.system sleep 3\nROLLBACK;\n' \
    "'walk'" "'Ana'" | sqlite3 "$DB" >/dev/null 2>&1 &
writer=$!
sleep 1
"$E" scores report --line demo --db "$DB" >"$T/busy" 2>"$T/err" || fail "report beside a writer: $(cat "$T/err")"
cmp -s "$T/before" "$T/busy" || fail "report beside a writer: not the same text"
wait $writer
echo "# report beside a writer holding the write lock: exit 0, the same $(wc -c <"$T/busy") bytes"
sqlite3 "$DB" "PRAGMA wal_checkpoint(TRUNCATE)" >/dev/null
page=$(sqlite3 "$DB" "SELECT max(pageno) FROM dbstat WHERE name='runs' AND pagetype='leaf'")
[ -n "$page" ] || fail "no leaf page of runs"
printf '\377' | dd of="$DB" bs=1 seek=$(( (page - 1) * 4096 )) conv=notrunc 2>/dev/null
for cmd in "report --line demo" "report --line demo --json" hash; do
    n=$((n + 1))
    # shellcheck disable=SC2086
    "$E" scores $cmd --db "$DB" >"$T/out" 2>"$T/err"
    rc=$?
    [ "$rc" = 1 ] || fail "scores $cmd on a damaged page: exit $rc, expected 1"
    grep -q "^$DB: .*malformed" "$T/err" || fail "scores $cmd on a damaged page: $(cat "$T/err")"
    grep -q "^All drivers" "$T/out" && fail "scores $cmd on a damaged page: the class block printed"
    echo "# scores $cmd, a damaged page: exit $rc, $(cat "$T/err")"
done
[ "$fails" = 0 ] || exit 1
echo "scores_walk.sh: ok"
