#!/bin/sh
# CLI tests of `ecodrive scores` and `ecodrive run --driver`, on real store files:
# recording, names that look like SQL and non-ASCII names round-tripping exactly,
# leaderboard, history and its trend, report, show, import twice, export, check,
# the default store location, and exit 2 on bad arguments.  SCORES_DB: the trainer's store
# to run it on instead of a new file (tests/scores_pg.sh: a database on a PostgreSQL server).
set -u
. tests/sh/lib.sh

DB="${SCORES_DB:-$T/trainer.db}"
N1="O'Brien; DROP TABLE runs;--"
N2="Núñez Ñandú"
N3='Say "hi", x'

# --- record
expect_rc 0 "$E" run --line demo --driver-model coast --driver "$N1" --db "$DB"
has "score "
has "recorded       run "
expect_rc 0 "$E" run --line demo --driver-model flatout --driver "$N2" --db "$DB" --json
has '"score":'
has '"run_id":"'
grep -q '"score":null' "$T/out" && fail "run --json: score is null"
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.8 --driver "$N2" --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.9 --driver "$N3" --db "$DB"
expect_rc 0 "$E" run --line test-stop --driver-model coast --driver "$N1" --db "$DB"

# --- leaderboard: one row per driver, names exact
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB"
has "$N1"
has "$N2"
has "$N3"
[ "$(grep -c '^ *[0-9]  ' "$T/out")" = 3 ] || fail "leaderboard: expected 3 drivers: $(cat "$T/out")"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --json
has '"driver":"O'"'"'Brien; DROP TABLE runs;--"'
has '"driver":"Núñez Ñandú"'
has '"driver":"Say \"hi\", x"'
has '"rank":3'

# --- history and trend
expect_rc 0 "$E" scores history --driver "$N2" --db "$DB"
has "History of $N2 — 2 runs"
has "trend          — (2 finished runs with a date: needs 3)"
expect_rc 0 "$E" scores history --driver "$N1" --db "$DB" --json
has '"trend":{"points_per_week":'
expect_rc 0 "$E" scores history --driver "nobody" --db "$DB"
has "0 runs"

# --- report, text and CSV
expect_rc 0 "$E" scores report --line demo --db "$DB"
has "runs 2"
expect_rc 0 "$E" scores report --line demo --db "$DB" --csv
grep -v '^#' "$T/out" | head -1 | grep -q '^driver,run,date,id,' || fail "report --csv header"
[ "$(grep -vc '^#' "$T/out")" = 5 ] || fail "report --csv: expected header + 4 runs"
has '"Say ""hi"", x",'

# --- show, by a prefix
id=$("$E" scores history --driver "$N3" --db "$DB" --json | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
expect_rc 0 "$E" scores show "$(echo "$id" | cut -c1-8)" --db "$DB"
has "run            $id"
has "driver         $N3"
has "timing points"
has "  − late"
has "events"
expect_rc 1 "$E" scores show ffffffffffff --db "$DB"
expect_rc 1 "$E" scores show "'; DROP" --db "$DB"

# --- import twice: no duplicates, nothing lost
LAP="$T/laptop.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver "Laptop Lúa" --db "$LAP"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver "Laptop Lúa" --db "$LAP"
expect_rc 0 "$E" scores import "$LAP" --db "$DB"
has "imported 2 runs"
has "0 already present"
expect_rc 0 "$E" scores import "$LAP" --db "$DB"
has "imported 0 runs"
has "2 already present"
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 7 runs"
echo "not a database" >"$T/junk.db"
expect_rc 1 "$E" scores import "$T/junk.db" --db "$DB"
expect_rc 1 "$E" scores import "$T/absent.db" --db "$DB"
[ -e "$T/absent.db" ] && fail "import created the file it was to read"

# --- export
expect_rc 0 "$E" scores export --db "$DB"
has '"schema_version":5'
[ "$(grep -o '"id":"' "$T/out" | wc -l)" = 7 ] || fail "export: expected 7 runs"
expect_rc 0 "$E" scores export --csv --db "$DB"
[ "$(grep -vc '^#' "$T/out")" = 8 ] || fail "export --csv: expected header + 7 runs"

# --- the default store: $ECODRIVE_DB, else under $HOME
ECODRIVE_DB="$T/env.db" expect_rc 0 "$E" run --line demo --driver-model coast --driver envy
[ -s "$T/env.db" ] || fail "\$ECODRIVE_DB not used"
HOME="$T/home" XDG_DATA_HOME= ECODRIVE_DB= expect_rc 0 "$E" run --line demo --driver-model coast --driver homer
[ -s "$T/home/.local/share/ecodrive/scores.db" ] || fail "default store under ~/.local/share/ecodrive not used"
HOME="$T/home" XDG_DATA_HOME= ECODRIVE_DB= expect_rc 0 "$E" scores leaderboard --line demo
has "homer"

# --- a bad policy is a FILE:LINE error
printf '[fuel]\nbonus_pr_pct = 1\n' >"$T/bad.ini"
expect_rc 1 "$E" run --line demo --driver-model coast --driver x --db "$DB" --policy "$T/bad.ini"
grep -q "bad.ini:2:" "$T/err" || fail "bad policy: expected FILE:LINE, got $(cat "$T/err")"

# --- usage: --help is 0, bad arguments 2
for sub in leaderboard history report show import export check; do
    expect_rc 0 "$E" scores $sub --help
    has "usage: ecodrive scores $sub"
done
expect_rc 0 "$E" scores --help
expect_rc 2 "$E" scores
expect_rc 2 "$E" scores bogus
expect_rc 2 "$E" scores leaderboard --db "$DB"
expect_rc 2 "$E" scores leaderboard --line demo --bogus --db "$DB"
expect_rc 2 "$E" scores history --db "$DB"
expect_rc 2 "$E" scores history --driver "$(printf 'a\tb')" --db "$DB"
expect_rc 2 "$E" scores show --db "$DB"
expect_rc 2 "$E" scores show a b --db "$DB"
expect_rc 2 "$E" scores import --db "$DB"
expect_rc 2 "$E" scores export extra --db "$DB"
expect_rc 2 "$E" scores report --line demo --json --csv --db "$DB"
expect_rc 2 "$E" scores leaderboard --line no-such-line --db "$DB"
expect_rc 2 "$E" run --line demo --driver-model coast --db "$DB"
expect_rc 2 "$E" run --line demo --driver-model coast --driver ""

# show's parts of a v2 run (tests/data/scores-v2.db, migrated on open): each part as stored,
# the unfinished part the v2 store had no column for as 0 (parts.h: since 3), not "nan"
cp tests/data/scores-v2.db "$T/v2.db"
v2run=$(sqlite3 tests/data/scores-v2.db "SELECT id FROM runs WHERE score=70 ORDER BY id LIMIT 1")
expect_rc 0 "$E" scores show "$v2run" --db "$T/v2.db"
has "  + fuel bonus             0.0"
has "  − stop accuracy          0.0"
has "  − not finished           0.0"
grep -q nan "$T/out" && fail "scores show of a v2 run prints nan"
[ "$(grep -c '^  [+−] ' "$T/out")" = 10 ] || fail "scores show of a v2 run: not the ten parts"

# libpq is loaded when a server is named (issue 27: linked, its start-up cost every command ~9 ms)
if command -v ldd >/dev/null; then
    ldd "$E" | grep -q 'libpq\.so' && fail "ecodrive is linked against libpq: $(ldd "$E" | grep libpq)"
fi

[ "$fails" = 0 ] || { echo "scores.sh: $fails failure(s)" >&2; exit 1; }
echo "scores.sh: ok"
