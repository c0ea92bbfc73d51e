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

[ "$fails" = 0 ] || exit 1
echo "scores_clock_rel: ok"
