# tests/sh/tmux.sh — the cab driven in a private tmux server (sourced by the tmux tests from the
# repository root, after TEST=NAME: `. tests/sh/tmux.sh`): $BIN the binary under test (absolute), $TMP a
# scratch directory, $TM the tmux command of this test's own server, both removed on exit; a
# window named cab is the test's to start.  Helpers: screen (the pane's text), fail MSG (says
# why, shows the screen, exits 1), wait_for REGEX [SECONDS], keys K…, and the cab's clock, km
# and secs HH:MM:SS.
command -v tmux >/dev/null || { echo "$TEST: tmux missing (apt-get install tmux)"; exit 1; }
case "$ECODRIVE" in /*) BIN=$ECODRIVE ;; *) BIN=$PWD/$ECODRIVE ;; esac
TMP=$(mktemp -d)
TM="tmux -L ecodrive-$TEST-$$"
cleanup() { $TM kill-server 2>/dev/null; rm -rf "$TMP"; }
trap cleanup EXIT INT TERM
screen() { $TM capture-pane -p -t cab 2>/dev/null; }
fail() { echo "FAIL: $*"; echo "---- screen ----"; screen; exit 1; }
wait_for() {
    n=$(( ${2:-10} * 10 ))
    while [ $n -gt 0 ]; do
        screen | grep -Eq -- "$1" && return 0
        sleep 0.1; n=$((n - 1))
    done
    return 1
}
keys() { for k in "$@"; do $TM send-keys -t cab "$k"; sleep 0.05; done; }
clock() { screen | sed -n 's/.*clock \([0-9:]*\).*/\1/p' | head -1; }
km() { screen | sed -n 's/.*km *\([0-9.]*\)  pk.*/\1/p' | head -1; }
secs() { echo "$1" | awk -F: '{print $1*3600+$2*60+$3}'; }
# cab_start CMD: (re)start the window cab at 100x30 running CMD on a fresh server (a new session
# on a server still exiting after its last one was killed fails with "server exited unexpectedly")
cab_start() {
    $TM kill-server 2>/dev/null
    while $TM has-session 2>/dev/null; do sleep 0.1; done
    sleep 0.2
    $TM new-session -d -s cab -x 100 -y 30 -c "$PWD" "$1"
}
