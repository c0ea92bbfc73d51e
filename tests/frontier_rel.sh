#!/bin/sh
# frontier on the shipped lines (issue 16, release only: two long lines planned): every point's
# plan on time at its allowance, as the engine judges the plan's replay (no late event, not
# even a sub-second one, every stop made) and its running time at or under the stretched
# timetable.  Before the fixes, valencia-cuenca +5 % was "late at Los Palancares by 0 s" (a
# timing point late by < 0.05 s passed the optimizer's check) and cuenca-aranjuez +15 % missed
# Aranjuez (the replay left Ontígola in another notch than planned: a script row at the
# station's km is due at once while the train stands at the stop).  And optimize at --dx 0.2
# on valencia-cuenca, late by a fraction of a second at Aldaia before.
. tests/sh/lib.sh

check_points() { # LINE FROM TO
    n=$((n + 1))
    expect_rc 0 "$E" frontier --line "$1" --stock 592 --from "$2" --to "$3" --points 2 --json
    sed 's/{"allowance_pct"/\n&/g' "$T/out" | sed -n 's/.*"allowance_pct":\([-0-9.]*\),"scheduled_s":\([0-9.]*\),"time_s":\([0-9.]*\),"fuel_l":\([0-9.]*\),"on_time":\([a-z]*\),"fault":\([^}]*\)}.*/\1 \2 \3 \5 \6/p' >"$T/pts"
    [ "$(wc -l <"$T/pts")" = 2 ] || { fail "$1: 2 points, $(wc -l <"$T/pts")"; return; }
    while read -r a s t ok fault; do
        [ "$ok" = true ] || fail "$1 $a %: not on time: $fault"
        le "$t" "$s" || fail "$1 $a %: plan time $t after its timetable $s"
    done <"$T/pts"
}
check_points valencia-cuenca 5 15
check_points cuenca-aranjuez 15 16
# the sub-second lateness at the published timetable too: at --dx 0.2 the plan was "late at
# Aldaia (km 5.3) by 0 s" and optimize wrote nothing (exit 1)
n=$((n + 1))
expect_rc 0 "$E" optimize --line valencia-cuenca --stock 592 --dx 0.2 --no-compare --out "$T/p.csv"

[ $fails -eq 0 ] && echo "frontier_rel.sh: ok ($n cases)" || { echo "frontier_rel.sh: $fails failures"; exit 1; }
