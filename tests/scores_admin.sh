#!/bin/sh
# Issue 13 part E, the trainer's desk (administration), on real runs and real stores:
# rescore (a run re-judged under a stricter policy scores what a run recorded under it
# scores; back under the first policy, what it scored; the same policy changes nothing,
# store hash identical; past judgements listed by show; checksums right), delete (with
# --dry-run; its rows and past judgements gone), rename-driver (merge; names normalised,
# a bidi NEW refused), import of several files (a good one imported, one with a changed
# value refused naming the file and the run by its checksum, one whose score does not add
# up under its own policy refused; exit 1; a run re-judged here is not a conflict), the
# v3 -> v4 migration of a real v3 store (tests/data/scores-v3, made by main's 018ed1f:
# every run and checksum kept, export the same but for schema_version) and export
# (one valid JSON object, the same keys and values as the v3 binary's).
set -u
. tests/sh/lib.sh

DB="$T/desk.db"
printf 'km,notch\n0,0\n' >"$T/zero.csv"
sed 's/^late_per_min = 3$/late_per_min = 6/; s/^penalty_per_pct = 0.5$/penalty_per_pct = 1/; s/^not_finished = 60$/not_finished = 80/' \
    scores/policy.ini >"$T/strict.ini"
[ "$(diff scores/policy.ini "$T/strict.ini" | grep -c '^>')" = 3 ] || fail "strict policy not made"
{ cat scores/policy.ini; echo "; the same values, one comment more"; } >"$T/same.ini"
sed 's/^base = 100$/base = 90/' scores/policy.ini >"$T/base90.ini"
grep -q '^base = 90$' "$T/base90.ini" || fail "base 90 policy not made"

# record_pair NAME ARGS...: one run into $DB under the default policy, the same run (same
# figures: the model is deterministic) without a store under strict.ini; scores kept
rec() {
    name=$1
    shift
    expect_rc 0 "$E" run --line demo "$@" --driver "$name" --db "$DB" --json
    eval "d_$name=\$(jq -r .score \"\$T/out\")"
    eval "id_$name=\$(jq -r .run_id \"\$T/out\")"
    expect_rc 0 "$E" run --line demo "$@" --policy "$T/strict.ini" --json
    eval "s_$name=\$(jq -r .score \"\$T/out\")"
}
rec Ana --driver-model coast
rec Bob --driver-model flatout
rec Cid --script "$T/zero.csv"
echo "# default: Ana $d_Ana Bob $d_Bob Cid $d_Cid; recorded under strict: Ana $s_Ana Bob $s_Bob Cid $s_Cid"
[ "$d_Ana" != "$s_Ana" ] && [ "$d_Bob" != "$s_Bob" ] && [ "$d_Cid" != "$s_Cid" ] || fail "strict policy changes nothing"
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/strict.ini" --json
strict_hash=$(jq -r .policy_hash "$T/out")
score_in_store() { "$E" scores show "$1" --json --db "$DB" | jq -r .score; }

# --- rescore under the policy the runs have (another file, same values): nothing changes
h0=$("$E" scores hash --db "$DB")
expect_rc 0 "$E" scores rescore --policy "$T/same.ini" --db "$DB"
has "rescored 0 runs"
has "3 already judged under it, unchanged"
h1=$("$E" scores hash --db "$DB")
echo "# rescore under the same policy: hash before $h0 after $h1"
[ "$h0" = "$h1" ] || fail "rescore under the runs' own policy changed the store: $h0 -> $h1"

# --- rescore under strict: each run scores what the same run recorded under strict scores
expect_rc 0 "$E" scores rescore --policy "$T/strict.ini" --db "$DB"
has "rescored 3 runs under $T/strict.ini (policy $strict_hash); 0 already judged under it, unchanged"
has "$(printf '%.12s' "$id_Ana")"
cat "$T/out" | sed 's/^/#   /'
for d in Ana Bob Cid; do
    eval "id=\$id_$d want=\$s_$d"
    got=$(score_in_store "$id")
    [ "$got" = "$want" ] || fail "rescored $d: $got, a run recorded under strict.ini: $want"
    "$E" scores show "$id" --json --db "$DB" >"$T/out"
    [ "$(jq -r .parts.policy_hash "$T/out")" = "$strict_hash" ] || fail "rescored $d: policy_hash not strict's"
done
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 3 runs"
expect_rc 0 "$E" scores leaderboard --line demo --policy "$T/strict.ini" --db "$DB" --json
[ "$(jq '.entries | length' "$T/out")" = 2 ] || fail "leaderboard under strict: expected Ana and Bob ranked"
expect_rc 0 "$E" scores show "$id_Ana" --db "$DB"
has "past judgements 1 (oldest first)"
has "1. score    $(printf '%.1f' "$d_Ana")"
# the same again: unchanged, hash identical
h2=$("$E" scores hash --db "$DB")
expect_rc 0 "$E" scores rescore --policy "$T/strict.ini" --db "$DB"
has "rescored 0 runs"
[ "$h2" = "$("$E" scores hash --db "$DB")" ] || fail "a second rescore under strict changed the store"
# --line of another line: nothing looked at
expect_rc 0 "$E" scores rescore --policy scores/policy.ini --line lines/valencia-cuenca --db "$DB"
has "rescored 0 runs"
[ "$h2" = "$("$E" scores hash --db "$DB")" ] || fail "rescore --line valencia-cuenca changed demo runs"

# --- back under the shipped policy (--line demo): every score as recorded, two past judgements
expect_rc 0 "$E" scores rescore --policy scores/policy.ini --line lines/demo --db "$DB"
has "rescored 3 runs"
for d in Ana Bob Cid; do
    eval "id=\$id_$d want=\$d_$d"
    got=$(score_in_store "$id")
    [ "$got" = "$want" ] || fail "rescored back $d: $got, recorded $want"
done
"$E" scores show "$id_Cid" --json --db "$DB" >"$T/out"
jq -e '(.judgements | length) == 2 and .judgements[0].seq == 1 and .judgements[1].seq == 2' "$T/out" >/dev/null \
    || fail "show --json: two past judgements expected: $(jq -c .judgements "$T/out")"
[ "$(jq -r '.judgements[1].score' "$T/out")" = "$s_Cid" ] || fail "Cid's second past judgement is not strict's"
expect_rc 0 "$E" scores check --db "$DB"
expect_rc 2 "$E" scores rescore --db "$DB"
expect_rc 1 "$E" scores rescore --policy "$T/nope.ini" --db "$DB"

# --- rename-driver: a merge, names normalised; a bidi NEW refused
expect_rc 0 "$E" scores rename-driver "Ana" " Bob  " --db "$DB"
has "renamed 1 run of 'Ana' to 'Bob', merged with the 1 run 'Bob' had"
expect_rc 0 "$E" scores history --driver Bob --db "$DB" --json
[ "$(jq '.runs | length' "$T/out")" = 2 ] || fail "history of Bob after the merge: $(head -c 200 "$T/out")"
expect_rc 0 "$E" scores check --db "$DB"
expect_rc 1 "$E" scores rename-driver "Nobody" "Zed" --db "$DB"
h3=$("$E" scores hash --db "$DB")
expect_rc 2 "$E" scores rename-driver "Bob" "$(printf '\342\200\256boB')" --db "$DB"
grep -q "U+202E" "$T/err" || fail "rename-driver to a bidi name: $(cat "$T/err")"
[ "$h3" = "$("$E" scores hash --db "$DB")" ] || fail "a refused rename changed the store"

# --- delete: --dry-run changes nothing; the run, its rows and past judgements go
expect_rc 0 "$E" scores delete "$(printf '%.8s' "$id_Cid")" --dry-run --db "$DB"
has "would delete run $id_Cid: driver Cid"
has "with 3 timing points"
has "2 past judgements"
[ "$h3" = "$("$E" scores hash --db "$DB")" ] || fail "delete --dry-run changed the store"
expect_rc 0 "$E" scores delete "$id_Cid" --db "$DB"
has "deleted run $id_Cid"
left=$(sqlite3 "$DB" "SELECT (SELECT count(*) FROM runs WHERE id='$id_Cid') + (SELECT count(*) FROM timing WHERE run_id='$id_Cid')
    + (SELECT count(*) FROM events WHERE run_id='$id_Cid') + (SELECT count(*) FROM judgements WHERE run_id='$id_Cid')")
[ "$left" = 0 ] || fail "delete left $left rows of the run"
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 2 runs"
expect_rc 1 "$E" scores delete "$id_Cid" --db "$DB"
grep -q "no run $id_Cid" "$T/err" || fail "delete twice: $(cat "$T/err")"
# each desk subcommand takes only its own options (cmd_scores_desk.c's table): refused, nothing done
for c in "delete $id_Cid --policy scores/policy.ini:--policy" "rescore --dry-run:--dry-run" "class list --undelete:--undelete" \
    "rename-driver Ana Bo --all-or-nothing:--all-or-nothing"; do
    expect_rc 2 "$E" scores ${c%%:*} --db "$DB"
    grep -qF "ecodrive scores ${c%% *}: ${c##*:} does not apply here" "$T/err" || fail "${c%%:*}: $(cat "$T/err")"
done

# --- import of several files: each all-or-nothing, named; exit 1 when one is refused
L1="$T/laptop1.db" L2="$T/laptop2.db" L3="$T/laptop3.db" L4="$T/laptop4.db"
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.95 --driver Eva --db "$L1"
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/base90.ini" --driver Fay --db "$L1"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Gus --db "$L2"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Hal --db "$L2"
cp "$L2" "$T/laptop2-orig.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ida --db "$L3"
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/base90.ini" --driver Jon --db "$L4"
# L2: one stop error changed by half a metre (a value in range: only the checksum sees it)
gus=$(sqlite3 "$L2" "SELECT id FROM runs WHERE driver='Gus'")
sqlite3 "$L2" "UPDATE timing SET stop_error_m = stop_error_m + 0.5 WHERE run_id='$gus' AND idx = 1"
# L3: a score that is not base + bonus - penalties under its policy (100)
sqlite3 "$L3" "UPDATE runs SET score = score + 5"
# L4: a run under base 90: its score adds up with 90 (imported), with 100 it would not
before=$("$E" scores hash --db "$DB")
expect_rc 1 "$E" scores import "$L1" "$L2" "$L3" "$L4" --db "$DB"
has "imported 2 runs from $L1, 0 already present"
has "refused $L2: nothing imported from it"
has "refused $L3: nothing imported from it"
has "imported 1 run from $L4, 0 already present"
has "4 files: 2 imported, 2 refused; 3 runs added"
grep -q "^ecodrive: $L2: run 1 (in file order, id $gus): its content does not match its checksum" "$T/err" \
    || grep -q "$L2.*run 1 (in file order, id $gus): its content does not match its checksum" "$T/err" \
    || fail "import of a changed run: $(cat "$T/err")"
grep -q "$L3.*score = .* is not base 100 + bonus" "$T/err" || fail "import of a forged score: $(cat "$T/err")"
sed 's/^/#   /' "$T/err"
[ "$(sqlite3 "$DB" "SELECT group_concat(driver, ',') FROM (SELECT driver FROM runs ORDER BY driver)")" = "Bob,Bob,Eva,Fay,Jon" ] \
    || fail "after the import: $(sqlite3 "$DB" 'SELECT driver FROM runs')"
expect_rc 0 "$E" scores check --db "$DB"
# the untouched laptop2 imports; a run re-judged here is still the same run: skipped, no conflict
expect_rc 0 "$E" scores rescore --policy "$T/strict.ini" --db "$DB"
expect_rc 0 "$E" scores import "$T/laptop2-orig.db" "$L1" --db "$DB"
has "imported 2 runs from $T/laptop2-orig.db, 0 already present"
has "imported 0 runs from $L1, 2 already present"
expect_rc 2 "$E" scores import --db "$DB"

# --- a real v3 store (main's 018ed1f) migrates to v5 keeping every run and checksum
cp tests/data/scores-v3/scores.db "$T/v3.db"
sums_before=$(sqlite3 "$T/v3.db" "SELECT id || ' ' || checksum FROM runs ORDER BY id")
expect_rc 0 "$E" scores check --db "$T/v3.db"
has "ok: 5 runs, 15 timing points, 32 events"
[ "$(sqlite3 "$T/v3.db" 'PRAGMA user_version')" = 5 ] || fail "v3 store not migrated to 5"
[ "$sums_before" = "$(sqlite3 "$T/v3.db" "SELECT id || ' ' || checksum FROM runs ORDER BY id")" ] \
    || fail "the migration changed checksums"
# export: one JSON object, the v3 binary's keys and values but for schema_version and started_utc
expect_rc 0 "$E" scores export --db "$T/v3.db"
jq -e '.schema_version == 5 and (.runs | length) == 5' "$T/out" >/dev/null || fail "export: not one JSON object of 5 runs"
# (to 1e-9: the v3 binary printed cJSON's 15 digits where they do not read back, 87.7797693413842 for
# 87.77976934138421; the export now prints the shortest text that does, docs/formats.md)
jq -S 'del(.schema_version, .started_utc) | walk(if type == "number" then (. * 1e9 | round) else . end)' "$T/out" >"$T/new.json"
jq -S 'del(.schema_version) | walk(if type == "number" then (. * 1e9 | round) else . end)' tests/data/scores-v3/export-v3.json >"$T/old.json"
cmp -s "$T/new.json" "$T/old.json" || fail "export differs from the v3 binary's: $(diff "$T/old.json" "$T/new.json" | head -5)"
expect_rc 0 "$E" scores export --csv --db "$T/v3.db"
[ "$(grep -vc '^#' "$T/out")" = 6 ] || fail "export --csv: expected header + 5 runs"
# the v3 store's base-90 run (Dee) imports from the migrated file: its own base is used
expect_rc 0 "$E" scores import "$T/v3.db" --db "$T/fresh.db"
has "imported 5 runs from $T/v3.db"
# export of an empty store is still one JSON object (a command that writes makes the empty
# store — here a delete that finds nothing; one that only reads never does, issue 18 §7)
"$E" scores delete 000000 --db "$T/empty.db" >/dev/null 2>&1
expect_rc 0 "$E" scores export --db "$T/empty.db"
jq -e '(.runs | length) == 0' "$T/out" >/dev/null || fail "export of an empty store: $(cat "$T/out")"

echo "scores_admin: $fails failure(s)"
[ "$fails" -eq 0 ]
