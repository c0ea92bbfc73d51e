#!/bin/sh
# The cab's pauses and stops, driven for real inside tmux (issue 15; release build only).
#   1  the start screen holds the clock until the first key;
#   2  stopped for 10 s at 64x (SIGSTOP, as Ctrl-Z in a shell), then SIGCONT: the train has not moved (it ran the whole line);
#      the cab comes back paused;
#   3  a window below 80x24 holds the clock;
#   5  TERM=dumb is refused with a clear message; under LANG=C station names are ASCII (a for á);
set -u
TEST=cab_trust_rel
. tests/sh/tmux.sh
cab_start "env XDG_DATA_HOME=$TMP/data LANG=C.UTF-8 $BIN drive --line test-flat --time 64 --db $TMP/s.db --driver t; echo EXITED \$?; sleep 60"
wait_for "clock starts with the first key" 10 || fail "the cab did not start"

# 1: the start screen
sleep 2
[ "$(clock)" = 08:00:00 ] || fail "the clock ran before the first key ($(clock))"

# 2: Ctrl-Z for 10 s
keys 6
sleep 1.5
keys - - - - - -                 # 1x: the km shown (10 m) cannot move between reading it and the stop
sleep 0.5
c0=$(clock); k0=$(km)
# (the pane's shell has no job control, so a Ctrl-Z key would find an orphaned process group,
# which the kernel does not stop: the stop is sent as a signal, as a shell's job control does)
pid=$(ps -o pid= --ppid "$($TM display -p -t cab '#{pane_pid}')" | tr -d ' ' | head -1)
kill -STOP "$pid"
sleep 10
kill -CONT "$pid"
wait_for "paused while suspended" 5 || fail "not paused after Ctrl-Z and SIGCONT"
c1=$(clock); k1=$(km)
[ $(( $(secs "$c1") - $(secs "$c0") )) -le 1 ] || fail "suspended 10 s: the clock went from $c0 to $c1"
awk "BEGIN{exit !($k1 - $k0 <= 0.02)}" || fail "suspended 10 s: the train moved from km $k0 to $k1"
sleep 1
[ "$(km)" = "$k1" ] || fail "paused after SIGCONT, the train moves ($k1 -> $(km))"

# 3: a window too small
keys + + + + + + Space
sleep 0.5
# too_small S: the window at 60x20 for S seconds, then back at 100x30
too_small() {
    $TM resize-window -t cab -x 60 -y 20
    wait_for "enlarge the window" || fail "no notice in a 60x20 window"
    sleep "$1"
    $TM resize-window -t cab -x 100 -y 30
    wait_for "limit now" || fail "the cab did not come back"
}
too_small 0.3
c2=$(clock)
too_small 3
c3=$(clock)
[ $(( $(secs "$c3") - $(secs "$c2") )) -le 60 ] || fail "3 s (192 s at 64x) in a 60x20 window: the clock went from $c2 to $c3"

# 5: TERM=dumb is refused with a message, before anything is drawn; LANG=C shows names in ASCII
env TERM=dumb XDG_DATA_HOME=$TMP/data "$BIN" drive --db "$TMP/s.db" </dev/null >"$TMP/dumb.out" 2>"$TMP/dumb.err"
rc=$?
[ $rc = 1 ] || fail "TERM=dumb: exit $rc, expected 1"
grep -q "TERM=dumb cannot show the cab" "$TMP/dumb.err" || fail "TERM=dumb: no clear message ($(cat "$TMP/dumb.err"))"
[ -s "$TMP/dumb.out" ] && fail "TERM=dumb: something was drawn on stdout"
cab_start "env XDG_DATA_HOME=$TMP/data LANG=C LC_ALL=C $BIN drive --db $TMP/s.db --driver t; echo EXITED \$?; sleep 60"
wait_for "ready at Villanueva de Practicas" 10 || fail "LANG=C: the origin's name is not shown in ASCII"
keys q y
wait_for "EXITED" 10 || fail "q y did not quit"

# 4 (not yet): the countdown at 64x passes in < 0.2 s; braking into the terminus by screen needs
# the drive slowed to 1x first (the engine's terminus stop is tests/test_engine.c's).
echo "cab_trust_rel: ok"
