#!/bin/sh
# Issue 13 findings 1–3, on real runs and a real store: a score is judged the same way as
# the runs it ranks against.  (1) a --dx 0.01 run and a stricter-policy run are not ranked
# with default runs, and the leaderboard says what it compares (the docs/formats.md keys); (2) an
# aborted run (script 0,0, never moves) scores far below a finished flatout run and is not
# ranked; history's trend counts finished runs only; (3) on demo flatout, coast, coast
# --vt 0.95 and the optimizer's plan get four different scores in the expected order, with
# the % over the reference shown.  Also: the built-in policy and an identical file (plus a
# comment) give one policy hash; run --json carries status, distance_km, options,
# policy_hash, ref_kind, ref_fuel_l.
set -u
. tests/sh/lib.sh

DB="$T/judge.db"
ROOT=$(pwd)
EA=$(cd "$(dirname "$E")" && pwd)/$(basename "$E")
printf 'km,notch\n0,0\n' >"$T/zero.csv"
sed 's/^late_per_min = 3$/late_per_min = 30/' scores/policy.ini >"$T/strict.ini"
grep -q '^late_per_min = 30$' "$T/strict.ini" || fail "strict policy not made"
{ cat scores/policy.ini; echo "; the same values, one comment more"; } >"$T/same.ini"

score_of() { jq -r .score "$T/out"; }

# --- (3) four demo runs, four scores in order: plan > coast > coast --vt 0.95 > flatout
expect_rc 0 "$E" optimize --line demo --stock 592 --out "$T/P.csv"
expect_rc 0 "$E" run --line demo --script "$T/P.csv" --driver Plan --db "$DB" --json
s_plan=$(score_of)
jq -e '.status == "finished" and .distance_km > 19.9 and .ref_kind == "plan" and (.ref_fuel_l > 0)
       and .options.dx_km == 0.1 and .options.nx == 1 and (.options.effects | type) == "object"
       and (.policy_hash | length) == 16' "$T/out" >/dev/null || fail "run --json: the docs/formats.md keys: $(cat "$T/out")"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Coast --db "$DB" --json
s_coast=$(score_of)
policy_default=$(jq -r .policy_hash "$T/out")
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.95 --driver Coast95 --db "$DB" --json
s_c95=$(score_of)
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Flatout --db "$DB"
has "fuel judged    +73.9 % against the reference (plan 21.1 l)"
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Flatout --db "$DB" --json
s_flat=$(score_of)
echo "# demo scores: plan $s_plan, coast $s_coast, coast --vt 0.95 $s_c95, flatout $s_flat"
lt "$s_coast" "$s_plan" && lt "$s_c95" "$s_coast" && lt "$s_flat" "$s_c95" \
    || fail "demo scores not in order plan > coast > coast 0.95 > flatout: $s_plan $s_coast $s_c95 $s_flat"
# none of them at the cap: flatout's fuel part is (73.9 − 2) × 0.5
jq -e '.fuel_capped == false and (.fuel_pct | . > 73 and . < 75)' "$T/out" >/dev/null || fail "flatout capped"

# --- (1) other options, another policy: recorded, not ranked with the default runs
expect_rc 0 "$E" run --line demo --driver-model coast --dx 0.01 --driver FineDx --db "$DB" --json
jq -e '.options.dx_km == 0.01' "$T/out" >/dev/null || fail "--dx 0.01 not in options"
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/strict.ini" --driver Strict --db "$DB" --json
[ "$(jq -r .policy_hash "$T/out")" != "$policy_default" ] || fail "a stricter policy has the default's hash"
# the same values in a file with another comment, and the built-in defaults (no policy.ini
# under the working directory): one hash
expect_rc 0 "$E" run --line demo --driver-model coast --policy "$T/same.ini" --driver Same --db "$DB" --json
[ "$(jq -r .policy_hash "$T/out")" = "$policy_default" ] || fail "an identical policy file hashes otherwise"
(cd "$T" && ECODRIVE_POLICY= "$EA" run --line "$ROOT/lines/demo" --stock "$ROOT/stock/592" \
    --driver-model coast --driver BuiltIn --db "$DB" --json) >"$T/out" 2>"$T/err" || fail "built-in run: $(cat "$T/err")"
[ "$(jq -r .policy_hash "$T/out")" = "$policy_default" ] || fail "the built-in policy hashes otherwise"

# --- (2) a run that never moves: far below a finished flatout run, not ranked
expect_rc 0 "$E" run --line demo --script "$T/zero.csv" --driver Zero --db "$DB" --json
jq -e '.status == "stopped_short" and .distance_km == 0' "$T/out" >/dev/null || fail "0,0 run: $(cat "$T/out")"
s_zero=$(score_of)
echo "# script 0,0: $s_zero (flatout $s_flat)"
lt "$s_zero" "$(awk -v f="$s_flat" 'BEGIN { print f - 100 }')" || fail "0,0 run scores $s_zero, flatout $s_flat"
expect_rc 0 "$E" run --line demo --script "$T/zero.csv"
has "not finished 160.0"

# --- the leaderboard: one group, said so, the docs/formats.md keys
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --json
jq -e 'has("line_hash") and has("stock_hash") and has("options") and has("policy_hash") and has("entries")' \
    "$T/out" >/dev/null || fail "leaderboard --json keys: $(cat "$T/out")"
jq -e '.entries | all(keys == ["date", "driver", "fuel_l", "rank", "run", "score", "time_s"])' "$T/out" \
    >/dev/null || fail "leaderboard entry keys"
[ "$(jq -r '.policy_hash' "$T/out")" = "$policy_default" ] || fail "leaderboard: not the policy in force"
ranked=$(jq -r '[.entries[].driver] | sort | join(",")' "$T/out")
[ "$ranked" = "BuiltIn,Coast,Coast95,Flatout,Plan,Same" ] || fail "ranked: $ranked"
[ "$(jq -r '.entries[0].driver' "$T/out")" = Plan ] || fail "the plan is not first"
[ "$(jq -r '.not_ranked' "$T/out")" = 3 ] || fail "not ranked: expected 3 (FineDx, Strict, Zero)"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB"
has "compared       finished runs on this line and stock content, made with options {\"dx_km\":0.1,\"nx\":1,"
has "and judged by policy $policy_default"
has "not ranked     3 runs on this line and stock: 1 unfinished, 2 with other options or policy"
grep -q 'FineDx\|Strict\|Zero' "$T/out" && fail "other runs ranked: $(cat "$T/out")"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --all
has "FineDx"
has "stopped_short"
# the other groups, chosen
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --dx 0.01 --json
[ "$(jq -r '[.entries[].driver] | join(",")' "$T/out")" = FineDx ] || fail "--dx 0.01 group: $(cat "$T/out")"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --policy "$T/strict.ini" --json
[ "$(jq -r '[.entries[].driver] | join(",")' "$T/out")" = Strict ] || fail "--policy group: $(cat "$T/out")"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --group --json
[ "$(jq '.groups | length' "$T/out")" = 3 ] || fail "--group: expected 3 groups: $(cat "$T/out")"
[ "$(jq '[.groups[] | select(.selected)] | .[0].finished' "$T/out")" = 7 ] || fail "--group: default group count"

# --- history: the unfinished run is shown, marked, not in the trend
expect_rc 0 "$E" scores history --driver Zero --db "$DB"
has "stopped_short"
has "* not finished: not counted in the trend (1 run)"
has "trend          — (0 finished runs with a date: needs 3)"
expect_rc 0 "$E" scores report --line demo --db "$DB"
has "runs 1 (finished 0)  best —  mean —"

# --- every run still matches its checksum
expect_rc 0 "$E" scores check --db "$DB"
has "ok: 10 runs"

# --- issue 27 finding 11: a run that overruns the terminus without stopping (a script that
# never brakes) is not `finished` but `overran`, stored so, never ranked; its score counts the
# missed stop and judges its fuel (it drove the whole line)
ODB="$T/over.db"
printf 'km,notch\n0,6\n' >"$T/over.csv"
expect_rc 0 "$E" run --line test-flat --script "$T/over.csv" --driver Over --db "$ODB" --json
[ "$(jq -r .status "$T/out")" = overran ] || fail "an overrun run's status is $(jq -r .status "$T/out"), not overran"
[ "$(jq -r .missed_stops "$T/out")" = 1 ] || fail "an overrun run: missed_stops $(jq -r .missed_stops "$T/out")"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver Fine --db "$ODB"
expect_rc 0 "$E" scores export --db "$ODB"
[ "$(jq -r '.runs[] | select(.driver == "Over") | .status' "$T/out")" = overran ] || fail "the stored status of an overrun is not overran"
[ "$(jq -r '.runs[] | select(.driver == "Over") | .parts.missed_penalty' "$T/out")" = 15 ] || fail "an overrun's missed stop is not counted"
[ "$(jq -r '.runs[] | select(.driver == "Over") | .parts.unfinished_penalty' "$T/out")" = 0 ] || fail "an overrun (the whole line driven) is charged as unfinished"
expect_rc 0 "$E" scores leaderboard --line test-flat --db "$ODB" --json
[ "$(jq -r '[.entries[].driver] | join(",")' "$T/out")" = Fine ] || fail "an overrun is ranked: $(cat "$T/out")"
expect_rc 0 "$E" scores check --db "$ODB"

[ "$fails" = 0 ] || { echo "scores_judge.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_judge.sh: ok"
