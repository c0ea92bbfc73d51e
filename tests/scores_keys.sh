#!/bin/sh
# Issue 13, findings 5 and 6, through the CLI on a real store written by the older
# ecodrive (tests/data/v2-legacy, see its README): a line's hash is over its parsed
# content (a CRLF copy, a BOM, a comment line, blanks give the same hash; a changed
# gradient another), runs stored under the old raw-byte hash are found again on the
# same leaderboard, and a driver has one name ("Ana", "Ana ", " Ana"; NFC and NFD
# "Çelik"), zero-width and bidi characters refused by --driver with the code point.
set -u
. tests/sh/lib.sh

D=tests/data/v2-legacy
DB="$T/s.db"
cp "$D/scores.db" "$DB"
S="--stock $D/592"

# --- the copies of the line
cp -r "$D/demo" "$T/demo"
cp -r "$D/demo" "$T/demo-crlf"
for f in "$T"/demo-crlf/*; do sed -i 's/$/\r/' "$f"; done
cp -r "$D/demo" "$T/demo-cmt"
sed -i '1a # a comment line' "$T/demo-cmt/profile.csv"
cp -r "$D/demo" "$T/demo-bom"
for f in "$T"/demo-bom/*.csv; do printf '\357\273\277' | cat - "$f" >"$f.new" && mv "$f.new" "$f"; done
printf '\n; a comment\n\n' >>"$T/demo-bom/line.ini"
sed -i 's/,/ , /g; 3a\
' "$T/demo-bom/stations.csv"
cp -r "$D/demo" "$T/demo-grad"
grep -q '^9,220$' "$T/demo-grad/profile.csv" || fail "profile.csv lacks the row 9,220"
sed -i 's/^9,220$/9,221/' "$T/demo-grad/profile.csv"
cp -r "$D/592" "$T/592-crlf"
for f in "$T"/592-crlf/*; do sed -i 's/$/\r/' "$f"; done

# line_hash and stock_hash of a run on line $1 with stock $2, from `scores export` (the docs/formats.md keys)
k=0
hashes() { k=$((k + 1))
    "$E" run --line "$1" --stock "$2" --driver-model coast --driver h --db "$T/h$k.db" >/dev/null 2>"$T/err" ||
        fail "run on $1: $(cat "$T/err")"
    "$E" scores export --db "$T/h$k.db" >"$T/x" 2>"$T/err" || fail "export: $(cat "$T/err")"
    printf '%s %s' "$(sed -n 's/.*"line_hash":"\([0-9a-f]*\)".*/\1/p' "$T/x")" \
        "$(sed -n 's/.*"stock_hash":"\([0-9a-f]*\)".*/\1/p' "$T/x")"; }
h=$(hashes "$T/demo" "$D/592")
echo "# demo: line and stock hash $h"
[ -n "${h% *}" ] || fail "no line hash in the leaderboard JSON"
for v in crlf cmt bom; do
    hv=$(hashes "$T/demo-$v" "$D/592")
    [ "$hv" = "$h" ] || fail "demo-$v: hashes $hv, the original's $h"
done
hs=$(hashes "$T/demo" "$T/592-crlf")
[ "$hs" = "$h" ] || fail "592 in CRLF: hashes $hs, the original's $h"
hg=$(hashes "$T/demo-grad" "$D/592")
echo "# demo with one altitude changed: $hg"
[ "${hg% *}" != "${h% *}" ] || fail "a changed gradient kept the line hash ${h% *}"
[ "${hg#* }" = "${h#* }" ] || fail "a changed gradient changed the stock hash"

# --- the old store: five runs under three raw-byte hashes, found again
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 5 runs"
expect_rc 0 "$E" scores leaderboard --line "$T/demo" $S --db "$DB"
has "line hash ${h% *}"
expect_rc 0 "$E" scores leaderboard --line "$T/demo-crlf" $S --db "$DB"
# (v2 runs rank in the group of the options and policy hash they were stored with: issue 13 part A)
expect_rc 0 "$E" scores leaderboard --line "$T/demo-cmt" $S --db "$DB" --json \
    --options '{"dx_km":0.1,"nx":"auto","effects":"stock"}' --policy-hash ""
[ "$(grep -o '"rank":' "$T/out" | wc -l)" = 3 ] || fail "after the migration: 3 drivers expected: $(cat "$T/out")"
for d in '"driver":"Ana"' '"driver":"Bea"' '"driver":"Çelik"'; do has "$d"; done
"$E" scores export --db "$DB" >"$T/x" || fail "export"
[ "$(grep -o "\"line_hash\":\"${h% *}\"" "$T/x" | wc -l)" = 5 ] || fail "not every run re-keyed: $(grep -o '"line_hash":"[0-9a-f]*"' "$T/x")"
[ "$(grep -o "\"stock_hash\":\"${h#* }\"" "$T/x" | wc -l)" = 5 ] || fail "not every stock re-keyed: $(grep -o '"stock_hash":"[0-9a-f]*"' "$T/x")"
[ "$(grep -o '"driver":"[^"]*"' "$T/x" | sort -u | wc -l)" = 3 ] || fail "names not normalised: $(grep -o '"driver":"[^"]*"' "$T/x")"
expect_rc 0 "$E" scores history --driver "Ana " --db "$DB"
has "— 2 runs"
expect_rc 0 "$E" scores history --driver "$(printf 'C\314\247elik')" --db "$DB"
has "— 2 runs"
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 5 runs"

# --- new runs: a CRLF checkout ranks with the original; a changed gradient apart
expect_rc 0 "$E" run --line "$T/demo-crlf" $S --driver-model coast --driver "  Dan   Ro " --db "$DB"
expect_rc 0 "$E" run --line "$T/demo-grad" $S --driver-model coast --driver "Eve" --db "$DB"
expect_rc 0 "$E" scores leaderboard --line "$T/demo" $S --db "$DB" --json
has '"driver":"Dan Ro"'
grep -q '"driver":"Eve"' "$T/out" && fail "a run on a changed gradient ranks with the original"
expect_rc 0 "$E" scores leaderboard --line "$T/demo-grad" $S --db "$DB" --json
has '"driver":"Eve"'

# --- names that would pose as another driver: refused with the code point, nothing written
h0=$("$E" scores hash --db "$DB")
for bad in "An$(printf '\342\200\213')a:U+200B (zero-width space)" "$(printf '\342\200\256')anA:U+202E (right-to-left override" \
    "Ana$(printf '\342\201\246'):U+2066" "$(printf '\357\273\277')Ana:U+FEFF" "Ana$(printf '\342\200\216'):U+200E" \
    "Ana$(printf '\330\234'):U+061C" "   :empty"; do
    name=${bad%%:*} why=${bad#*:}
    expect_rc 2 "$E" run --line "$T/demo" $S --driver-model coast --driver "$name" --db "$DB"
    grep -qF -- "$why" "$T/err" || fail "--driver '$name': expected '$why' in: $(cat "$T/err")"
    expect_rc 2 "$E" drive --line "$T/demo" $S --driver "$name" --db "$DB"
    grep -qF -- "$why" "$T/err" || fail "drive --driver '$name': expected '$why' in: $(cat "$T/err")"
    expect_rc 2 "$E" scores history --driver "$name" --db "$DB"
done
echo "# refused: $(cat "$T/err")"
[ "$("$E" scores hash --db "$DB")" = "$h0" ] || fail "a refused name changed the store"

# --- issue 27 Build, names: a look-alike of a driver in the store (Cyrillic А, full-width Ａ) or
# a mixed-script name is refused by run / batch with --driver, the existing name shown, exit 2,
# nothing recorded, unless --new-driver
SDB="$T/spoof.db"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver Ana --db "$SDB"
hs=$("$E" scores hash --db "$SDB")
for name in "$(printf '\320\220na')" "An$(printf '\320\260')" "$(printf '\357\274\241')na"; do
    expect_rc 2 "$E" run --line test-flat --driver-model coast --driver "$name" --db "$SDB"
    grep -qF "ecodrive run: --driver '$name' looks like the driver 'Ana' already in $SDB (confusable, UTS #39); nothing recorded (--new-driver if it is another driver)" "$T/err" \
        || fail "run --driver '$name': $(cat "$T/err")"
done
expect_rc 2 "$E" run --line test-flat --driver-model coast --driver "B$(printf '\320\265')a" --db "$SDB"
grep -qF "mixes scripts" "$T/err" || fail "a mixed-script name: $(cat "$T/err")"
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\ntest-flat,592,,coast,,,,\n' >"$T/spoof-jobs.csv"
expect_rc 2 "$E" batch "$T/spoof-jobs.csv" --driver "$(printf '\320\220na')" --db "$SDB"
grep -qF "ecodrive batch: --driver" "$T/err" || fail "batch --driver look-alike: $(cat "$T/err")"
[ "$("$E" scores hash --db "$SDB")" = "$hs" ] || fail "a refused look-alike recorded something"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver "$(printf '\320\220na')" --new-driver --db "$SDB"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver "$(printf '\320\220na')" --db "$SDB"
[ "$(sqlite3 "$SDB" 'SELECT count(DISTINCT driver) FROM runs')" = 2 ] || fail "--new-driver did not make a second driver"

# --- issue 27 finding 11: an effect at values that change nothing (mass and Davis at the
# stock's own) does not split the group; one that changes something does
NDB="$T/neutral.db"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver Plain --db "$NDB" --json
plain=$(jq -r .fuel_l "$T/out")
expect_rc 0 "$E" run --line test-flat --driver-model coast --effect mass=mass_t:135 --driver OwnMass --db "$NDB" --json
[ "$(jq -r .fuel_l "$T/out")" = "$plain" ] || fail "the stock's own mass changed the run ($(jq -r .fuel_l "$T/out") l, not $plain l)"
expect_rc 0 "$E" run --line test-flat --driver-model coast --effect davis=a_kN:3.216,b_kN_per_kmh:0.03291,c_kN_per_kmh2:0.000244 \
    --driver OwnDavis --db "$NDB" --json
[ "$(jq -c .options "$T/out")" = '{"dx_km":0.1,"nx":1,"effects":{"curve":{"formula":"r8","scale":1},"tunnel":{"factor":2}}}' ] \
    || fail "a neutral davis is in the run's options: $(jq -c .options "$T/out")"
expect_rc 0 "$E" run --line test-flat --driver-model coast --effect mass=mass_t:150 --driver Heavy --db "$NDB"
expect_rc 0 "$E" scores leaderboard --line test-flat --db "$NDB" --json
[ "$(jq -r '[.entries[].driver] | sort | join(",")' "$T/out")" = OwnDavis,OwnMass,Plain ] \
    || fail "neutral effects split the group: $(jq -c '[.entries[].driver]' "$T/out")"
[ "$(jq -r .not_ranked "$T/out")" = 1 ] || fail "the heavier train is not in a group of its own: $(cat "$T/out")"
expect_rc 0 "$E" scores leaderboard --line test-flat --effect mass=mass_t:135 --db "$NDB" --json
[ "$(jq -r '.entries | length' "$T/out")" = 3 ] || fail "--effect mass at the stock's own selects another group: $(cat "$T/out")"

[ "$fails" = 0 ] || { echo "scores_keys.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_keys.sh: ok"
