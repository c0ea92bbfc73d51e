#!/bin/sh
# A crash in the cab leaves the terminal usable (issue 28; release build, inside tmux): the cab
# killed with SIGSEGV (as a wild write in an edited save did) and with SIGABRT: afterwards the
# shell's terminal is back in its own modes (canonical input and echo on, as before the cab),
# not in curses' raw mode, and the exit is the signal's.
set -u
TEST=cab_crash_rel
. tests/sh/tmux.sh
for sig in SEGV:11 ABRT:6; do
    num=${sig#*:}
    sig=${sig%:*}
    cab_start "env XDG_DATA_HOME=$TMP/data LANG=C.UTF-8 $BIN drive --line demo --db $TMP/s.db --driver t; echo EXITED \$?; stty -a | tr ' ' '\n' | grep -x -e '-*icanon' -e '-*echo' | tr '\n' ' '; echo MODES; sleep 60"
    wait_for "clock starts with the first key" 10 || fail "$sig: the cab did not start"
    pid=$(ps -o pid= --ppid "$($TM display -p -t cab '#{pane_pid}')" | tr -d ' ' | head -1)
    sleep 1
    kill -$sig "$pid"
    wait_for "MODES" 10 || fail "$sig: the shell did not go on after the crash"
    screen | grep -q "^icanon echo MODES" || fail "$sig: the terminal is left in the cab's modes: $(screen | grep MODES)"
    want=$((128 + num))
    screen | grep -q "EXITED $want" || fail "$sig: not the signal's exit ($want): $(screen | grep EXITED)"
done
echo "cab_crash_rel: ok"
