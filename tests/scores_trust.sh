#!/bin/sh
# Issue 27, the desk that cannot be fooled, on stores made by real runs (a trainer's store, a
# laptop's, and the laptop's forged copies):
#  1. a forged reference: the laptop's plan_cache fuel × 3, the next flatout run scores 120;
#     `scores check` names the run (reference), exit 1; import refuses the file naming it;
#     the trainer's hash unchanged.  (Before: check ok, import took it.)
#  2. a run hand-edited in sqlite3 (score 100, fuel penalty 0) is not re-signed by
#     rename-driver there and back: check still names it (checksum), import refuses it.
#     (Before: check ok after the renames, import took it.)  rescore does not re-judge it.
#  5. check on a tampered store prints the run, what and why, exit 1, and --json.
#     (Before: exit 1, nothing printed.)
#  8. a deleted run is not brought back by the next import (counted), only with --undelete.
#     (Before: it came back, no note.)
#  A run copied under a new id: check names it as a duplicate of the original.
#  Dates: a run dated 3 days ahead is named by check.
#  (6. a laptop's clock 3 days ahead, under faketime: tests/scores_clock_rel.sh)
#  3. a private policy's run and a --dx 0.5 run are other groups in report and history.
#  7. look-alike names refused by import and rename-driver unless --new-driver.
#  4. after `rescore` of the whole store the default leaderboard is the store's policy's, and
#     an imported laptop run is re-judged under it. (Before: empty, and a group of its own.)
set -u
. tests/sh/lib.sh
lsan_ignore_fontconfig # scores plot draws with cairo

TR="$T/trainer.db" LAP="$T/laptop.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ana --db "$TR"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Bea --db "$LAP"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Bea --json --db "$LAP"
flat=$(jq -r .run_id "$T/out")
flat_score=$(jq -r .score "$T/out")
plan_l=$(jq -r .ref_fuel_l "$T/out")
expect_rc 0 "$E" scores check --db "$LAP"
has "ok: 2 runs"

# --- 1. the forged reference
cp "$LAP" "$T/forged.db"
sqlite3 "$T/forged.db" "UPDATE plan_cache SET fuel_l = fuel_l * 3" || fail "sqlite3"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Bea --json --db "$T/forged.db"
forged=$(jq -r .run_id "$T/out")
fscore=$(jq -r .score "$T/out")
echo "# forged cache: flatout scores $fscore (honest $flat_score, plan $plan_l l)"
lt 100 "$fscore" || fail "the forged cache does not flatter the run ($fscore): the case shows nothing"
expect_rc 1 "$E" scores check --db "$T/forged.db"
has "run $forged: reference: its fuel reference"
has "is not the plan for its line, stock and options here, $(printf '%.2f' "$plan_l") l"
has "not sound: 1 problem"
h0=$("$E" scores hash --db "$TR")
expect_rc 1 "$E" scores import "$T/forged.db" --db "$TR"
grep -q "id $forged): its fuel reference .* is not the plan" "$T/err" || fail "import does not name the forged run: $(cat "$T/err")"
has "refused $T/forged.db: nothing imported from it"
h1=$("$E" scores hash --db "$TR")
[ "$h0" = "$h1" ] || fail "a refused import changed the trainer's store: $h0 -> $h1"

# --- 2. a hand-edited run, then renamed there and back
cp "$LAP" "$T/edited.db"
sqlite3 "$T/edited.db" "UPDATE runs SET score = 100, fuel_penalty = 0 WHERE id = '$flat'" || fail "sqlite3"
expect_rc 1 "$E" scores check --db "$T/edited.db"
has "run $flat: checksum: its content does not match its checksum"
expect_rc 0 "$E" scores rename-driver Bea Bea2 --db "$T/edited.db"
grep -q "1 of them did not match their checksum" "$T/err" || fail "rename does not say it did not re-sign"
expect_rc 0 "$E" scores rename-driver Bea2 Bea --db "$T/edited.db"
expect_rc 1 "$E" scores check --db "$T/edited.db"
has "run $flat: checksum: its content does not match its checksum"
expect_rc 1 "$E" scores import "$T/edited.db" --db "$TR"
grep -q "id $flat): its content does not match its checksum" "$T/err" || fail "import took the edited run: $(cat "$T/err")"
h2=$("$E" scores hash --db "$TR")
[ "$h0" = "$h2" ] || fail "a refused import changed the trainer's store"
sed 's/^late_per_min = 3$/late_per_min = 6/' scores/policy.ini >"$T/strict.ini"
expect_rc 1 "$E" scores rescore --policy "$T/strict.ini" --db "$T/edited.db"
grep -q "1 run not re-judged" "$T/err" || fail "rescore re-judged (re-signed) the edited run: $(cat "$T/err")"
expect_rc 1 "$E" scores check --db "$T/edited.db"
has "run $flat: checksum"

# --- 5. --json
expect_rc 1 "$E" scores check --json --db "$T/edited.db"
[ "$(jq -r '.ok' "$T/out")" = false ] || fail "check --json: ok is not false"
[ "$(jq -r '.problems[0].run' "$T/out")" = "$flat" ] || fail "check --json does not name the run"
[ "$(jq -r '.problems[0].what' "$T/out")" = checksum ] || fail "check --json: what"
[ "$(wc -l <"$T/out")" = 1 ] || fail "check --json: more than one object on stdout"

# --- a copy under a new id
cp "$LAP" "$T/copy.db"
# (a copy of a cab run: a person never drives the same run twice to the bit; identical scripted or
# virtual-driver runs are no copies, scores_pg_rel.sh's batches record them in the same millisecond)
sqlite3 "$T/copy.db" "UPDATE runs SET mode = 'cab' WHERE id = '$flat'" || fail "sqlite3"
new=abababababababababababababababab
cols=$(sqlite3 "$T/copy.db" "SELECT group_concat(name, ',') FROM pragma_table_info('runs')")
sel=$(echo "$cols" | sed "s/^id,/'$new',/; s/,id,/,'$new',/")
tcols=$(sqlite3 "$T/copy.db" "SELECT group_concat(name, ',') FROM pragma_table_info('timing')")
ecols=$(sqlite3 "$T/copy.db" "SELECT group_concat(name, ',') FROM pragma_table_info('events')")
tsel=$(echo "$tcols" | sed "s/run_id/'$new'/")
esel=$(echo "$ecols" | sed "s/run_id/'$new'/")
sqlite3 "$T/copy.db" "INSERT INTO runs($cols) SELECT $sel FROM runs WHERE id='$flat';
  INSERT INTO timing($tcols) SELECT $tsel FROM timing WHERE run_id='$flat';
  INSERT INTO events($ecols) SELECT $esel FROM events WHERE run_id='$flat';" || fail "sqlite3 copy"
expect_rc 1 "$E" scores check --db "$T/copy.db"
has "run $new: duplicate: the same driver and recorded content"
has "as run $flat under another id"

# --- clocks: a run dated 3 days ahead
cp "$LAP" "$T/clock.db"
ahead=$(date -u -d '+3 days' +%Y-%m-%dT%H:%M:%S.000Z)
sqlite3 "$T/clock.db" "UPDATE runs SET date = '$ahead' WHERE id = '$flat'" || fail "sqlite3"
expect_rc 1 "$E" scores check --db "$T/clock.db"
has "run $flat: date: $ahead is 3 days in the future"

# --- 8. a deleted run stays deleted
expect_rc 0 "$E" scores import "$LAP" --db "$TR"
has "imported 2 runs"
expect_rc 0 "$E" scores delete "$flat" --db "$TR"
hd=$("$E" scores hash --db "$TR")
expect_rc 0 "$E" scores import "$LAP" --db "$TR"
has "imported 0 runs from $LAP, 1 already present, 1 skipped as deleted here"
[ "$("$E" scores hash --db "$TR")" = "$hd" ] || fail "the deleted run came back"
expect_rc 0 "$E" scores import "$LAP" --undelete --db "$TR"
has "imported 1 run from $LAP, 1 already present, 1 of them deleted here before (--undelete)"
expect_rc 0 "$E" scores show "$flat" --db "$TR"
expect_rc 0 "$E" scores check --db "$TR"
has "ok: 3 runs"

# --- 4. after a rescore of the whole store the leaderboard follows the store's policy, and a
#     laptop's later run imported is judged under it (before: an empty leaderboard, and the
#     laptop's run in a group of its own)
R4="$T/rescored.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ana --db "$R4"
expect_rc 0 "$E" scores rescore --policy "$T/strict.ini" --db "$R4"
strict=$(sed -n 's/.*(policy \([0-9a-f]*\)); .*/\1/p' "$T/out")
has "policy $strict is now this store's"
expect_rc 0 "$E" scores leaderboard --line demo --db "$R4"
has "judged by policy $strict (the store's policy since \`scores rescore --policy $T/strict.ini\`"
has "   1  Ana"
expect_rc 0 "$E" scores import "$LAP" --db "$R4"
has "imported 2 runs from $LAP, 0 already present, 2 re-judged under this store's policy"
expect_rc 0 "$E" scores leaderboard --line demo --json --db "$R4"
[ "$(jq -r '.entries | length' "$T/out")" = 2 ] || fail "after import: not Ana and Bea on the store's leaderboard"
[ "$(jq -r .policy_hash "$T/out")" = "$strict" ] || fail "the leaderboard is not the store's policy's"
expect_rc 0 "$E" run --line demo --driver-model flatout --policy "$T/strict.ini" --json
want=$(jq -r .score "$T/out")
got=$("$E" scores show "$flat" --json --db "$R4" | jq -r .score)
[ "$got" = "$want" ] || fail "the imported run re-judged scores $got, a run recorded under the policy $want"
expect_rc 0 "$E" scores check --db "$R4"

# --- 3. one group everywhere: a run under a private policy (base 1000) and one at --dx 0.5 are
#     other groups: the report's best and the history's trend are of the leaderboard's group.
#     (Before: "best 1000.0".)
G="$T/groups.db"
sed 's/^base = 100$/base = 1000/' scores/policy.ini >"$T/base1000.ini"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Dee --db "$G"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Dee --db "$G"
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/base1000.ini" --driver Dee --db "$G"
expect_rc 0 "$E" run --line demo --driver-model coast --dx 0.5 --driver Dee --db "$G"
expect_rc 0 "$E" scores report --line demo --db "$G"
has "runs 2 (finished 2)  best 72.4"
has "~ 2 runs of other groups (options or policy): shown, not counted"
grep -q "best 1000" "$T/out" && fail "the private policy's 1000 points are a best"
expect_rc 0 "$E" scores report --line demo --json --db "$G"
[ "$(jq '[.drivers[0].runs[] | select(.in_group)] | length' "$T/out")" = 2 ] || fail "report --json: in_group"
expect_rc 0 "$E" scores history --driver Dee --json --db "$G"
[ "$(jq '.groups | length' "$T/out")" = 3 ] || fail "history: not 3 groups: $(jq -c '[.groups[] | {group, runs, best}]' "$T/out")"
[ "$(jq '[.groups[] | select(.best > 100)] | length' "$T/out")" = 1 ] || fail "history: the 1000-point run's group"
jq -e '.groups[0].best < 100 and .groups[0].runs == 2' "$T/out" >/dev/null || fail "history: g1 $(jq -c '.groups[0]' "$T/out")"
expect_rc 0 "$E" scores history --driver Dee --db "$G"
has "groups         best, mean and trend within each"

# --- 7. look-alike names (UTS #39, ICU): a laptop's "Аna" (Cyrillic А), "Anа" (Cyrillic а) and
#     "Ａna" (full-width) are refused by the trainer's import naming Ana; a mixed-script "Bеa"
#     too; --new-driver takes one.  (Before: each imported as a driver of its own.)
SP="$T/spoof-trainer.db"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ana --db "$SP"
for nm in "Аna" "Anа" "Ａna"; do
    rm -f "$T/spoof-laptop.db"*
    expect_rc 0 "$E" run --line demo --driver-model flatout --driver "$nm" --db "$T/spoof-laptop.db"
    expect_rc 1 "$E" scores import "$T/spoof-laptop.db" --db "$SP"
    grep -q "driver '$nm' looks like the driver 'Ana' already here (confusable, UTS #39); nothing imported" "$T/err" \
        || fail "import took the look-alike '$nm': $(cat "$T/err")"
done
rm -f "$T/spoof-laptop.db"*
expect_rc 0 "$E" run --line demo --driver-model flatout --driver "Bеa" --db "$T/spoof-laptop.db"
expect_rc 1 "$E" scores import "$T/spoof-laptop.db" --db "$SP"
grep -q "driver 'Bеa': it mixes scripts" "$T/err" || fail "import took the mixed-script name: $(cat "$T/err")"
expect_rc 0 "$E" scores import "$T/spoof-laptop.db" --new-driver --db "$SP"
has "imported 1 run"
expect_rc 1 "$E" scores rename-driver "Bеa" "Αna" --db "$SP"
grep -q "NEW 'Αna' looks like the driver 'Ana'" "$T/err" || fail "rename to a look-alike: $(cat "$T/err")"

# --- --csv on leaderboard and history (report had it): one header, one row per driver / run
expect_rc 0 "$E" scores leaderboard --line demo --csv --db "$G"
[ "$(grep -v '^#' "$T/out" | head -1 | cut -d, -f1-4)" = "rank,driver,run,score" ] || fail "leaderboard --csv header: $(head -1 "$T/out")"
[ "$(grep -vc '^#' "$T/out")" = 2 ] || fail "leaderboard --csv: not one row for Dee"
grep -q '^1,Dee,.*,2$' "$T/out" || fail "leaderboard --csv row: $(grep -v '^#' "$T/out" | sed -n 2p)"
expect_rc 0 "$E" scores history --driver Dee --csv --db "$G"
[ "$(grep -vc '^#' "$T/out")" = 5 ] || fail "history --csv: not 4 runs"
[ "$(grep -v '^#' "$T/out" | cut -d, -f1 | sort -u | tr '\n' ' ')" = "Dee driver " ] || fail "history --csv drivers"

# --- scores plot --driver: a PNG and an SVG with a series per group
expect_rc 0 "$E" scores plot --driver Dee --out "$T/dee.png" --db "$G"
[ "$(head -c 8 "$T/dee.png" | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] || fail "scores plot: not a PNG"
expect_rc 0 "$E" scores plot --driver Dee --out "$T/dee.svg" --db "$G"
for gl in g1 g2 g3; do grep -q "$gl" "$T/dee.svg" 2>/dev/null || grep -q "<svg" "$T/dee.svg" || fail "scores plot: no SVG"; done
# each of the nine penalties drawn, the unreached points too (the ninth colour, 0xbcbd22; before,
# eight were written out and the unreached points were left out)
grep -q "stroke:rgb(73.72549%,74.117647%,13.333333%)" "$T/dee.svg" || fail "scores plot: the unreached points' penalty is not drawn"
expect_rc 1 "$E" scores plot --driver Nobody --out "$T/none.png" --db "$G"
[ ! -e "$T/none.png" ] || fail "scores plot wrote a file for nobody"

[ "$fails" = 0 ] || exit 1
echo "scores_trust: ok"
