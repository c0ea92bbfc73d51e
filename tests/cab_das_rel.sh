#!/bin/sh
# The cab's live advisory and re-plan, driven for real inside tmux (issue 15; release build only):
#   1  following the plan: the predicted arrival at the next stop and a target band, no re-plan;
#   2  a deliberate mistake (notch 6 held far past the plan's coasting point): the cab re-plans
#      from the train's state; paused at once, the ghost stands near the train (not where the old
#      plan is), the screen says "re-planned", and the arrival shown is the re-plan's.
set -u
TEST=cab_das_rel
. tests/sh/tmux.sh
ghost_km() { screen | sed -n 's/^ ghost . km \([0-9.]*\) .*/\1/p' | head -1; }
cab_start "env XDG_DATA_HOME=$TMP/data LANG=C.UTF-8 $BIN drive --line demo --time 16 --db $TMP/s.db --driver t; echo EXITED \$?; sleep 60"
wait_for "clock starts with the first key" 10 || fail "the cab did not start"

# 1: notch 5 as the plan does (it powers in notch 4-5 to about 100 km/h, coasts from km 2.9)
$TM send-keys -t cab 5
wait_for "arr 08:05:[0-9]+ [-+]?[0-9]+ s  target [0-9]+-[0-9]+ km/h" 5 || fail "no predicted arrival and target band"
sleep 2
screen | grep -q "RE-PLAN" && fail "re-planned while following the plan"

# 2: the mistake: notch 6 and held (the plan coasts from km 2.9 at about 100 km/h)
$TM send-keys -t cab 6
wait_for "RE-PLAN 1 from km" 30 || fail "notch 6 held past the plan: no re-plan"
$TM send-keys -t cab Space
wait_for "PAUSED" 3 || fail "Space did not pause"
sleep 0.3
screen | grep -q "re-planned 1" || fail "the advisory line does not say re-planned"
k=$(km); g=$(ghost_km)
from=$(screen | sed -n 's/.*RE-PLAN 1 from km \([0-9.]*\) .*/\1/p')
awk "BEGIN{exit !($from > 2.9)}" || fail "re-planned at km $from, before the plan coasts"
awk "BEGIN{d = $k - $g; exit !(d < 0.3 && d > -0.3)}" || fail "after the re-plan the ghost is at km $g, the train at km $k"
# the arrival the advisory shows is the re-plan's (the log's), within the few seconds driven since
eta=$(screen | sed -n 's/.*  arr \(08:[0-9:]*\) .*/\1/p' | head -1)
rp=$(screen | sed -n 's/.*RE-PLAN 1 from km [0-9.]* at [0-9]* km\/h: Los Tejares del Monte \(08:[0-9:]*\) .*/\1/p')
[ -n "$eta" ] && [ -n "$rp" ] || fail "no arrival shown ($eta) or logged ($rp)"
d=$(( $(secs "$eta") - $(secs "$rp") ))
[ $d -le 8 ] && [ $d -ge -8 ] || fail "the advisory's arrival $eta is not the re-plan's $rp"
[ -n "${CAB_DAS_SCREEN:-}" ] && screen >"$CAB_DAS_SCREEN"
$TM send-keys -t cab q y
wait_for "EXITED" 10 || fail "q y did not quit"
echo "cab_das_rel: ok"
