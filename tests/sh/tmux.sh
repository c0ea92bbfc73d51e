# tests/sh/tmux.sh — what the tmux cab tests share (sourced from the repository root after
# setting TMUX_NAME, e.g. `TMUX_NAME=ecodrive-test . tests/sh/tmux.sh`): the binary as an absolute
# path in $BIN, a scratch directory $TMP, the private tmux server $TM (`tmux -L NAME-PID-N`; a
# part moves to the next one with next_server) killed with its socket files on exit, and
# fail / wait_for / keys on the session `cab`.
set -u
command -v tmux >/dev/null || { echo "$(basename "$0" .sh): tmux missing (apt-get install tmux)"; exit 1; }
case "$ECODRIVE" in /*) BIN=$ECODRIVE ;; *) BIN=$PWD/$ECODRIVE ;; esac
TMP=$(mktemp -d)
NSERVER=0
TM="tmux -L $TMUX_NAME-$$-0"
cleanup() {
    $TM kill-server 2>/dev/null
    rm -rf "$TMP"
    rm -f "${TMUX_TMPDIR:-/tmp}/tmux-$(id -u)/$TMUX_NAME-$$-"*   # the servers' socket files
}
trap cleanup EXIT INT TERM
# fail WHY: say why, show the screen, stop
fail() {
    echo "FAIL: $*"
    echo "---- screen ----"
    $TM capture-pane -p -t cab 2>/dev/null
    exit 1
}
# wait_for PATTERN [SECONDS]: poll the pane until the (grep -E) pattern shows
wait_for() {
    n=$(( ${2:-10} * 10 ))
    while [ $n -gt 0 ]; do
        $TM capture-pane -p -t cab 2>/dev/null | grep -Eq -- "$1" && return 0
        sleep 0.1
        n=$((n - 1))
    done
    return 1
}
keys() { for k in "$@"; do $TM send-keys -t cab "$k"; sleep 0.05; done; }
# next_server: kill the server in use and move $TM to a fresh one (no race with the one going away)
next_server() {
    $TM kill-server 2>/dev/null
    NSERVER=$((NSERVER + 1))
    TM="tmux -L $TMUX_NAME-$$-$NSERVER"
}
