#!/bin/sh
# Save and resume a run, driven for real inside tmux (issue 15; release build only):
#   1  q then s saves the run to $XDG_DATA_HOME/ecodrive/saved and quits; nothing is recorded;
#   2  drive --resume goes on where it was saved (km, clock, the rows before), the clock held
#      until the first key; quitting it records the run once, as one run from km 0, and the
#      save is gone (a second --resume has nothing to resume);
#   3  a saved file that is not one is refused with FILE:LINE, exit 1 (where the run goes,
#      --db, is the resuming command's: a save never carries it);
#   4  drive --from/--to (unique starts of names, any case) starts at rest at --from at its
#      departure time; q r shows the results of the part (its heading, timing points, timetable
#      time, distance, delay at --to) and so does the summary after the cab; an unknown or
#      ambiguous station is bad usage (exit 2).
set -u
TEST=cab_resume_rel
. tests/sh/tmux.sh
ENV="env XDG_DATA_HOME=$TMP/data LANG=C.UTF-8"
runs() { "$BIN" scores export --db "$TMP/s.db" 2>/dev/null | grep -c '"id"'; }

# 1: drive a little, save
cab_start "$ENV $BIN drive --line demo --time 64 --db $TMP/s.db --driver t 2>$TMP/err1; echo EXITED \$?; sleep 60"
wait_for "clock starts with the first key" 10 || fail "the cab did not start"
keys 6
sleep 1.5
keys - - - - - - Space
sleep 0.5
c0=$(clock); k0=$(km)
awk "BEGIN{exit !($k0 > 0.3)}" || fail "the train did not move (km $k0)"
keys q
wait_for "s    save it and quit" 3 || fail "the quit dialog does not offer to save"
keys s
wait_for "EXITED 0" 10 || fail "q s did not quit"
grep -q "the run is saved at km" "$TMP/err1" || fail "no word of the save: $(cat "$TMP/err1")"
n=$(ls "$TMP/data/ecodrive/saved/"*.run 2>/dev/null | wc -l)
[ "$n" = 1 ] || fail "$n saved files, expected 1"
[ "$(runs)" = 0 ] || fail "a saved run was recorded"

# 2: resume, check where it is, go on a little, quit: recorded once
cab_start "$ENV $BIN drive --resume --db $TMP/s.db 2>$TMP/err2; echo EXITED \$?; sleep 60"
wait_for "resumed at km" 10 || fail "drive --resume did not resume"
sleep 1
[ "$(clock)" = "$c0" ] || fail "resumed: the clock is $(clock), saved at $c0 (or it ran before the first key)"
[ "$(km)" = "$k0" ] || fail "resumed at km $(km), saved at km $k0"
keys 6                           # the first key starts the clock
sleep 1
k1=$(km)
awk "BEGIN{exit !($k1 > $k0)}" || fail "the resumed train does not go on (km $k0 -> $k1)"
keys q y
wait_for "EXITED" 10 || fail "q y did not quit"
[ "$(runs)" = 1 ] || fail "$(runs) runs recorded, expected 1"
id=$("$BIN" scores export --db "$TMP/s.db" | sed -n 's/.*"id":"\([0-9a-f]*\)".*/\1/p' | head -1)
"$BIN" scores show "$id" --db "$TMP/s.db" >"$TMP/show.txt" 2>&1 || fail "scores show: $(cat "$TMP/show.txt")"
grep -q "aborted" "$TMP/show.txt" || fail "the resumed run is not recorded as aborted: $(head -5 "$TMP/show.txt")"
# one run: its time and distance count from the origin's departure, the part before the save too
t=$("$BIN" scores export --db "$TMP/s.db" | sed -n 's/.*"time_s":\([0-9.]*\),.*/\1/p' | head -1)
s0=$(echo "$c0" | awk -F: '{print $1*3600+$2*60+$3 - 8*3600}')
awk "BEGIN{exit !($t >= $s0)}" || fail "the recorded run lasts $t s, the part before the save alone $s0 s"
ls "$TMP/data/ecodrive/saved/"*.run >/dev/null 2>&1 && fail "the save is still there after the run was recorded"
$ENV "$BIN" drive --resume </dev/null >/dev/null 2>"$TMP/err3"; rc=$?
[ $rc = 1 ] && grep -q "no saved run" "$TMP/err3" || fail "a second --resume: exit $rc: $(cat "$TMP/err3")"

# 3: a broken save
mkdir -p "$TMP/data/ecodrive/saved"
printf 'ecodrive-saved-run 1\nline_hash 0123456789abcdef\nstock_hash 0123456789abcdef\nbogus\n' >"$TMP/data/ecodrive/saved/x.run"
$ENV "$BIN" drive --resume </dev/null >/dev/null 2>"$TMP/err4"; rc=$?
[ $rc = 1 ] && grep -q "x.run:1: saved by an older ecodrive" "$TMP/err4" || fail "a broken save: exit $rc: $(cat "$TMP/err4")"
$ENV "$BIN" drive --resume --line demo </dev/null >/dev/null 2>"$TMP/err5"; rc=$?
[ $rc = 2 ] || fail "--resume with another option: exit $rc: $(cat "$TMP/err5")"

# 4: practise a part
cab_start "$ENV $BIN drive --line demo --from 'los TEJ' --to peñ --db $TMP/s.db --driver t; echo EXITED \$?; sleep 60"
wait_for "practising Los Tejares del Monte - Peñarroble" 10 || fail "--from/--to: not practising the part"
[ "$(km)" = 6.50 ] || fail "--from Los Tejares: the train is at km $(km)"
[ "$(clock)" = 08:06:00 ] || fail "--from Los Tejares: the clock is $(clock), not its departure 08:06:00"
screen | grep -q "next: Peñarroble" || fail "--from Los Tejares: the next station is not Peñarroble"
keys Up Up Up Up                 # the first key starts the clock
sleep 1
keys q r                         # end here: the results of the part, not of the line
wait_for "^ RESULTS " 10 || fail "q r did not show the results"
screen | grep -q "RESULTS  part Los Tejares del Monte – Peñarroble" || fail "part results: the heading names no part"
screen | grep -q "(timetable 0:09:00)" || fail "part results: not the part's timetable (08:06:00 to 08:15:00)"
screen | grep -q "delay at Peñarroble" || fail "part results: no delay at --to"
screen | grep -Eq "Villanueva|Puerto de Ensayo" && fail "part results: stations outside the part listed"
screen | grep -Eq "^ Los Tejares del Monte +6\.5 +dep" || fail "part results: the part does not start at Los Tejares"
d=$(screen | sed -n 's/.*distance \([0-9.]*\) km.*/\1/p')
awk "BEGIN{exit !($d < 1)}" || fail "part results: distance $d km, not counted from km 6.5"
keys q
wait_for "EXITED" 10 || fail "q did not leave the results"
screen | grep -q "^part  *Los Tejares del Monte – Peñarroble, timetable 0:09:00" || fail "the summary names no part"
screen | grep -Eq "^  (Villanueva|Los Tejares|Puerto)" && fail "the summary lists timing points outside the part"
screen | grep -Eq "^running time   0:00:[0-9]{2} " || fail "the summary's time does not count from 08:06:00"
# scores show of the part (issue 26, finding 8): its own plan and section, its end by name
pid=$("$BIN" scores export --db "$TMP/s.db" | jq -r '.runs[] | select(.options.part != null) | .id' | head -1)
[ -n "$pid" ] || fail "no part run in the store"
"$BIN" scores show "$pid" --db "$TMP/s.db" >"$TMP/part.txt" 2>&1 || fail "scores show of the part: $(cat "$TMP/part.txt")"
grep -q "^delay .* at Peñarroble, " "$TMP/part.txt" || fail "scores show calls the part's end: $(grep '^delay' "$TMP/part.txt")"
grep -q "reference plan of the part Los Tejares del Monte - Peñarroble" "$TMP/part.txt" \
    || fail "scores show: not the part's plan: $(grep '^sections' "$TMP/part.txt")"
grep -Eq "^  (Villanueva|Puerto de Ensayo|Prácticas)" "$TMP/part.txt" && fail "scores show lists a section outside the part"
[ "$(grep -c '^  Los Tejares del Monte - Peñarroble ' "$TMP/part.txt")" = 1 ] || fail "scores show: not the part's one section"
for bad in "--from Nowhere" "--from P" "--from Peñarroble --to Los"; do
    $ENV "$BIN" drive --line demo $bad </dev/null >/dev/null 2>"$TMP/err6"; rc=$?
    [ $rc = 2 ] || fail "drive $bad: exit $rc, expected 2: $(cat "$TMP/err6")"
done
echo "cab_resume_rel: ok"
