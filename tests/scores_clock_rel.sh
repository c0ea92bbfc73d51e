#!/bin/sh
# Issue 27, finding 6 (release lane only: libfaketime's preload does not go with ASan's or
# valgrind's): a laptop whose clock is 3 days ahead records a run (faketime), the laptop's
# other run is honest; the trainer's import takes the honest one and refuses the other naming
# the real reason ("3 days in the future"), exit 1; --all-or-nothing refuses the file; check
# lists the date.  (Before: the whole laptop refused, "not an ISO-8601 UTC time that exists".)
set -u
. tests/sh/lib.sh
# --- 6. clocks: a laptop whose clock is 3 days ahead (faketime) records a run; the trainer's
#     import takes its honest run and refuses that one naming the real reason; with
#     --all-or-nothing the file is refused.  (Before: the whole laptop refused, "not an ISO-8601
#     UTC time that exists".)
CLK="$T/clock-laptop.db"
expect_rc 0 faketime -f '+3d' "$E" run --line demo --driver-model coast --driver Cid --json --db "$CLK"
future=$(jq -r .run_id "$T/out")
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Cid --json --db "$CLK"
honest=$(jq -r .run_id "$T/out")
expect_rc 1 "$E" scores import "$CLK" --db "$T/clock-trainer.db"
has "imported 1 run from $CLK, 0 already present, 1 refused for its date"
grep -q "id $future): date .* is 3 days in the future (the recording machine's clock was wrong); not imported" "$T/err" \
    || fail "the refused run is not named with its real reason: $(cat "$T/err")"
expect_rc 0 "$E" scores show "$honest" --db "$T/clock-trainer.db"
expect_rc 1 "$E" scores import "$CLK" --all-or-nothing --db "$T/clock-trainer2.db"
grep -q "id $future): its date .* is 3 days in the future" "$T/err" || fail "--all-or-nothing: $(cat "$T/err")"
has "refused $CLK: nothing imported from it"
expect_rc 1 "$E" scores check --db "$CLK"
has "run $future: date:"

# --- the recorder's clock (issue 27 Build: "the recorder warns when the clock is before the
#     line's file date or after now + 5 min"): run, batch; check lists a 1979 date.  The line's
#     files copied now (their modification time is today).
cp -r lines/test-flat "$T/flat"
RDB="$T/recorder.db"
expect_rc 0 faketime -f '-1d' "$E" run --line "$T/flat" --driver-model coast --driver Cid --db "$RDB"
grep -q "^ecodrive run: warning: the clock says .*, 1 day before $T/flat/.* was last written (.*); the run is recorded with that date" \
    "$T/err" || fail "a clock behind the line's files: no warning: $(cat "$T/err")"
expect_rc 0 faketime -f '+3d' "$E" run --line "$T/flat" --driver-model coast --driver Cid --db "$RDB"
grep -q "^ecodrive run: warning: the clock says .*, 3 days ahead of the file system's clock" "$T/err" \
    || fail "a clock 3 days ahead: no warning: $(cat "$T/err")"
expect_rc 0 faketime '1979-06-01 08:00:00' "$E" run --line "$T/flat" --driver-model coast --driver Cid --db "$RDB"
grep -q "^ecodrive run: warning: the clock says 1979-06-01T08:00:..Z, before 2020" "$T/err" \
    || fail "a 1979 clock: no warning: $(cat "$T/err")"
expect_rc 0 "$E" run --line "$T/flat" --driver-model coast --driver Cid --db "$RDB"
[ ! -s "$T/err" ] || fail "a right clock warned: $(cat "$T/err")"
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\n%s,592,,coast,,,,\n' "$T/flat" >"$T/jobs.csv"
expect_rc 0 faketime -f '+3d' "$E" batch "$T/jobs.csv" --driver Cid --db "$RDB"
grep -q "^ecodrive batch: warning: the clock says .*, 3 days ahead" "$T/err" || fail "batch: no clock warning: $(cat "$T/err")"
expect_rc 1 "$E" scores check --db "$RDB"
grep -q "date: 1979-06-01T08:00:.*is before 2020" "$T/out" || fail "check does not list the 1979 date: $(cat "$T/out")"
[ "$(grep -c "in the future" "$T/out")" = 2 ] || fail "check does not list both runs of the clock 3 days ahead: $(cat "$T/out")"

[ "$fails" = 0 ] || exit 1
echo "scores_clock_rel: ok"
