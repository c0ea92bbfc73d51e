# tests/sh/tmux.sh — the cab driven in a private tmux server, what the tmux tests share (sourced
# from the repository root after naming the test: `TEST=NAME . tests/sh/tmux.sh`; TMUX_NAME is
# taken too).  $BIN the binary under test (absolute), $TMP a scratch directory, $TM the tmux
# command of this test's own server (next_server moves to a fresh one, no race with the one going
# away); servers, their socket files and $TMP removed on exit.  A window named cab is the test's to
# start (cab_start CMD).  Helpers: screen (the pane's text), fail MSG (says why, shows the screen,
# exits 1), wait_for REGEX [SECONDS], keys K…, and the cab's clock, km and secs HH:MM:SS.
command -v tmux >/dev/null || { echo "${TEST:-$TMUX_NAME}: tmux missing (apt-get install tmux)"; exit 1; }
case "$ECODRIVE" in /*) BIN=$ECODRIVE ;; *) BIN=$PWD/$ECODRIVE ;; esac
TMP=$(mktemp -d)
TMUX_NAME=${TMUX_NAME:-ecodrive-$TEST}
NSERVER=0
TM="tmux -L $TMUX_NAME-$$-0"
cleanup() {
    $TM kill-server 2>/dev/null
    rm -rf "$TMP"
    rm -f "${TMUX_TMPDIR:-/tmp}/tmux-$(id -u)/$TMUX_NAME-$$-"*   # the servers' socket files
}
trap cleanup EXIT INT TERM
screen() { $TM capture-pane -p -t cab 2>/dev/null; }
fail() { echo "FAIL: $*"; echo "---- screen ----"; screen; exit 1; }
# wait_for PATTERN [SECONDS]: poll the pane until the (grep -E) pattern shows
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
# next_server: kill the server in use and move $TM to a fresh one
next_server() {
    $TM kill-server 2>/dev/null
    NSERVER=$((NSERVER + 1))
    TM="tmux -L $TMUX_NAME-$$-$NSERVER"
}
# cab_start CMD: (re)start the window cab at 100x30 running CMD, on a fresh server
cab_start() {
    next_server
    $TM new-session -d -s cab -x 100 -y 30 -c "$PWD" "$1"
}
