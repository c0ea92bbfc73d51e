#!/bin/sh
# The cab, driven for real inside tmux (release build only: slow under ASan).
#   1  demo line: the ghost of the optimizer's plan (its log line, the ghost line at
#      100x30 and at 80x24, g hides and shows it), notch 6, gather speed, OVERSPEED over
#      the limit, brake to a stop at Los Tejares, shrink the window to 60x20 and back,
#      skip stops before BRAKE NOW, drive to the end, the results screen and its totals, q quits cleanly; the run is in
#      the score store.
#   2  Ctrl-C (SIGINT) on a monochrome ASCII terminal: the process exits, the terminal
#      is restored (no alternate screen left), the run is kept as aborted.
#   3  q then y quits at once, and the run is kept as aborted.
#   4  SIGHUP (kill -HUP of the cab process): exit 129, terminal restored, the run
#      kept as aborted in the store.
#   5  the terminal closed under the cab (tmux kill-server): the cab records the run
#      as aborted and exits; no process is left.
#   6  a store that cannot be written (its directory missing): q y keeps the run
#      pending and says where; the next opening of the store records it.
# Each part uses its own private tmux server (-L ecodrive-test-PID-N), killed after it.
TMUX_NAME=ecodrive-test
. tests/sh/tmux.sh
start() { # start ENV... : a 100x30 session running the cab on a fresh server, pane kept after exit
    next_server
    $TM new-session -d -s cab -x 100 -y 30 -c "$PWD" \
        "env XDG_DATA_HOME=$TMP/data $* $BIN drive --db ${CABDB:-$TMP/scores.db} --driver tester; echo EXITED \$?; sleep 60"
    wait_for "ready at Villanueva" 10 || fail "the cab did not start"
}

# ---- 1: a whole drive on the demo line ----
start LANG=C.UTF-8
keys Space                       # pause: from here the run moves only by the skip key (deterministic)
wait_for "PAUSED" || fail "pause not shown"
wait_for "ghost: fuel-minimal plan, [0-9.]+ l, on time" || fail "no ghost log line"
GHOST='^ ghost . km [0-9]+\.[0-9]+  ([0-9.]+ k?m (ahead|behind)( \([0-9]+ s\))?|level with it)  here: (notch [1-6]( \(depart now\))?|coast|brake [0-9.]+( rest [0-9]+ m [a-z ]+)?|hold, depart [0-9:]+)  (coast from km [0-9]+\.[0-9]|no coasting ahead)'
wait_for "$GHOST" || fail "no ghost line at the start"
keys 6
wait_for "NOTCH 6" || fail "notch 6 not shown"
keys n                           # runs until the first advice: over 120 km/h near km 4.2
wait_for "OVERSPEED \+[0-9.]+ km/h at km" || fail "no OVERSPEED advice when over the limit"
wait_for "$GHOST" || fail "no ghost line while driving"
$TM resize-window -t cab -x 80 -y 24
wait_for "$GHOST" || fail "no ghost line at 80x24"
$TM capture-pane -p -t cab | grep -Eq '^ ghost .*coast from km [0-9]+\.[0-9]$' || fail "the ghost line is cut at 80x24"
[ -n "${CAB_CAPTURE:-}" ] && $TM capture-pane -p -t cab > "$CAB_CAPTURE"
keys g
wait_for "ghost hidden \(g shows it\)" || fail "g did not hide the ghost"
$TM capture-pane -p -t cab | grep -Eq "$GHOST" && fail "the ghost line is still shown after g"
keys g
wait_for "$GHOST" || fail "g did not show the ghost again"
$TM resize-window -t cab -x 100 -y 30
wait_for "limit now" || fail "the cab did not come back to 100x30"
v=$($TM capture-pane -p -t cab | sed -n 's/^ *\([0-9.]*\) km\/h.*/\1/p' | head -1)
[ "${v%.*}" -ge 100 ] 2>/dev/null || fail "the train did not gather speed (speed '$v' km/h)"
keys n                           # to a few seconds before the braking point for the stop at km 6.5
wait_for "braking point ahead" || fail "skip did not stop before the braking point"
$TM capture-pane -p -t cab | grep -q "BRAKE NOW" && fail "skip ran on into BRAKE NOW"
keys n n n                       # holding n: no skip into the braking point
wait_for "no skip: braking point within" || fail "skip went on into the braking point"
keys Space                       # drive on to BRAKE NOW, then pause again
wait_for "BRAKE NOW" 5 || fail "no BRAKE NOW a few seconds after the skip"
keys Space
wait_for "PAUSED" || fail "pause not shown"
keys b b b b b                   # brake -2.5
wait_for "BRAKE -2.5" || fail "brake position not shown"
keys n n n n
wait_for "stopped at Los Tejares del Monte" || fail "did not stop at the station"
wait_for "^ +0\.0 km/h" || fail "speed not 0 at the station"

$TM resize-window -t cab -x 60 -y 20
wait_for "enlarge the window" || fail "no notice in a 60x20 window"
$TM resize-window -t cab -x 100 -y 30
wait_for "limit now" || fail "the cab did not come back after the resize"
$TM capture-pane -p -t cab | grep -q EXITED && fail "the cab died on resize"

keys 6 n                         # the skip serves the dwell; then drive through to the end at 64x
keys + + + Space                 # (skip never runs past a stop: the terminus at notch 6 is by time;
                                 #  it is passed without stopping: recorded as overran, issue 27)
wait_for "RESULTS" 40 || fail "no results screen at the end of the line"
wait_for "l/km" || fail "no fuel per km in the totals"
for w in "fuel [0-9.]+ l" "CO2 [0-9.]+ kg" "cost [0-9.]+" "time 0:[0-9]+:[0-9]+" "delay at the terminus" \
         "advices: overspeed [1-9]" "harsh braking [0-9]" "score +-?[0-9]" "recorded as overran" "time-distance"; do
    wait_for "$w" 2 || fail "results: '$w' missing"
done
keys Tab
wait_for "speed and maximum speed" || fail "Tab does not show the speed graph"
keys q
wait_for "EXITED 0" || fail "q on the results did not exit 0"
$TM capture-pane -p -t cab | grep -q "running time" || fail "no summary printed after the cab"
[ "$($TM display -p -t cab '#{alternate_on}')" = 0 ] || fail "alternate screen left on after exit"

# ---- 2: Ctrl-C on a monochrome ASCII terminal ----
start TERM=vt100 LANG=C
keys 6
wait_for "NOTCH 6" || fail "notch 6 not shown (vt100)"
sleep 1
$TM send-keys -t cab C-c
wait_for "EXITED 130" || fail "Ctrl-C did not end the cab with status 130"
[ "$($TM display -p -t cab '#{alternate_on}')" = 0 ] || fail "Ctrl-C left the alternate screen on"
$TM capture-pane -p -t cab | grep -q "interrupted (signal 2)" || fail "no interruption message"
$TM capture-pane -p -t cab | grep -q "recorded as aborted" || fail "the interrupted run was not kept as aborted"

# ---- 3: q then y ----
start LANG=C.UTF-8
keys 6 n q
wait_for "Quit this run" || fail "no quit confirmation"
keys y
wait_for "EXITED 0" || fail "q y did not quit"
$TM capture-pane -p -t cab | grep -q "recorded as aborted" || fail "q y: the run was not kept as aborted"
aborted_runs() { "$BIN" scores export --db "$TMP/scores.db" 2>/dev/null | grep -o '"status":"aborted"' | wc -l; }
cab_pid() { ps -o pid= --ppid "$($TM display -p -t cab '#{pane_pid}')" | tr -d ' ' | head -1; }

# ---- 4: SIGHUP while driving ----
n0=$(aborted_runs)
start LANG=C.UTF-8
keys 6 n
pid=$(cab_pid)
[ -n "$pid" ] || fail "no cab process"
kill -HUP "$pid"
wait_for "EXITED 129" || fail "SIGHUP did not end the cab with status 129"
[ "$($TM display -p -t cab '#{alternate_on}')" = 0 ] || fail "SIGHUP left the alternate screen on"
$TM capture-pane -p -t cab | grep -q "interrupted (signal 1)" || fail "no SIGHUP message"
$TM capture-pane -p -t cab | grep -q "recorded as aborted" || fail "SIGHUP: the run was not kept as aborted"
[ "$(aborted_runs)" = $((n0 + 1)) ] || fail "SIGHUP: the store has $(aborted_runs) aborted runs, expected $((n0 + 1))"

# ---- 5: the terminal closed under the cab ----
start LANG=C.UTF-8
keys 6 n
pid=$(cab_pid)
[ -n "$pid" ] || fail "no cab process"
$TM kill-server
i=0
while kill -0 "$pid" 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
kill -0 "$pid" 2>/dev/null && { kill -KILL "$pid"; fail "the cab (pid $pid) is still running 10 s after its terminal closed"; }
[ "$(aborted_runs)" = $((n0 + 2)) ] || fail "terminal closed: the store has $(aborted_runs) aborted runs, expected $((n0 + 2))"
"$BIN" scores check --db "$TMP/scores.db" >/dev/null || fail "terminal closed: scores check"

# ---- 6: a store that cannot be written ----
CABDB="$TMP/later/scores.db" start LANG=C.UTF-8
keys 6 n q
wait_for "Quit this run" || fail "no quit confirmation (pending)"
keys y
wait_for "EXITED 0" || fail "q y did not quit (pending)"
$TM capture-pane -p -J -t cab | grep -q "kept pending in" || fail "the cab did not say the run is kept pending"
ls "$TMP/data/ecodrive/pending/"*.json >/dev/null 2>&1 || fail "no pending file under \$XDG_DATA_HOME/ecodrive/pending"
mkdir "$TMP/later"
XDG_DATA_HOME=$TMP/data "$BIN" scores check --db "$TMP/later/scores.db" 2>"$TMP/err" | grep -q "^ok: 1 runs" \
    || fail "the pending cab run was not recorded: $(cat "$TMP/err")"
ls "$TMP/data/ecodrive/pending/"*.json >/dev/null 2>&1 && fail "the pending file is left after recording"
echo "cab_drive_rel: ok"
