#!/bin/sh
# The ghost follower (issue 26; release build only): a driver that does exactly what the cab's
# `here:` line says, through the tmux screen, and nothing else — `notch N` sets N, `coast` 0,
# `brake X` the brake keys to X (b / Left, 0.5 a press), `hold` keeps the train at rest — must
# make every scheduled stop within ±20 m of its km and keep every timing point (no LATE, no
# MISSED STOP, no STOPPED SHORT; the results say late 0, missed stops 0).  Driven at 64× on demo
# whole and on a part of Valencia–Cuenca, at 8× on a part of each, and at 64× on an imported
# TTOBench line (Yizhuang, 13 stops).  The stop errors are read from the cab's log ("stopped at NAME, +N m") as
# the run goes and from the results table at the end.
#   FOLLOW_ONLY=NAME runs one drive (demo64, demo8, vc64, vc8, tto64).
set -u
TEST=cab_follow_rel
. tests/sh/tmux.sh

# follow LABEL TIME DRIVE-ARGS…: drive the line following the ghost, then judge the run
follow() {
    label=$1 comp=$2
    shift 2
    next_server
    $TM new-session -d -s cab -x 120 -y 40 -c "$PWD" \
        "env XDG_DATA_HOME=$TMP/data LANG=C.UTF-8 $BIN drive --time $comp --db $TMP/$label.db --driver follower $*; echo EXITED \$?; sleep 600"
    wait_for "clock starts with the first key" 20 || fail "$label: the cab did not start"
    : >"$TMP/log.$label"
    n=0 t0=$(date +%s) pace=$(awk -v c="$comp" 'BEGIN { printf "%.4f", 0.8 / c }')
    while :; do
        s=$(screen)
        case "$s" in *RESULTS*) break ;; *EXITED*) fail "$label: the cab exited while driving" ;; esac
        # stopped and continued by something outside the test (SIGSTOP, SIGCONT), the cab pauses
        # itself: go on, as a driver would (before, the follower looked 20000 times at a paused cab)
        case "$s" in *"paused while suspended"*) printf '%s\n' "$s" | head -1 | grep -q PAUSED && $TM send-keys -t cab Space ;; esac
        # what the here: line asks and what the controller is at now -> the keys to press
        k=$(printf '%s\n' "$s" | awk -v lf="$TMP/log.$label" '
            /^[0-9][0-9]:[0-9][0-9]:[0-9][0-9]  (stopped at|STOPPED SHORT|MISSED STOP|LATE|RE-PLAN|re-plan refused|.*: (late [0-9]|[0-9]+ s ahead|[0-9]+ min [0-9]+ s ahead|on time))/ { print >>lf }
            /^ ghost / && !ask { i = index($0, "here: "); if (i) { split(substr($0, i + 6), w, " "); ask = w[1]; arg = w[2]; gsub(/[^a-z]/, "", ask) } }
            /NOTCH [0-6]/ && !cur { match($0, /NOTCH [0-6]/); cur = "notch"; cv = substr($0, RSTART + 6, 1) }
            /BRAKE -[0-9.]+/ && !cur { match($0, /BRAKE -[0-9.]+/); cur = "brake"; cv = substr($0, RSTART + 7, RLENGTH - 7) }
            /COAST  0/ && !cur { cur = "notch"; cv = 0 }
            END {
                if (ask == "hold") { if (cur == "notch" && cv > 0) print "c"; exit }
                if (ask == "coast") { ask = "notch"; arg = 0 }
                if (ask == "notch") { if (!(cur == "notch" && cv == arg)) print arg; exit }
                if (ask == "brake") {
                    want = int(arg * 2 + 0.5); have = cur == "brake" ? int(cv * 2 + 0.5) : 0
                    out = cur == "brake" ? "" : "c"
                    for (; have < want; have++) out = out " b"
                    for (; have > want; have--) out = out " Left"
                    print out
                }
            }')
        [ -n "$k" ] && $TM send-keys -t cab $k
        [ -n "${FOLLOW_TRACE:-}" ] && printf '%s\n' "$s" | grep -E '^ ghost|km/h +STOP| km/h$|NOTCH|BRAKE|COAST|clock|OVERSPEED|arr ' | tr '\n' '|' >>"$FOLLOW_TRACE" && echo " KEYS $k" >>"$FOLLOW_TRACE"
        n=$((n + 1))
        [ $n -gt 20000 ] && fail "$label: still driving after 20000 looks"
        # a look costs ~15 ms of CPU (tmux and awk); one every 0.8 s of the line's time at most
        # (12.5 ms at 64x, 0.1 s at 8x: the 8x follower lags the line less than the 64x one did
        # unpaced), so the follower does not take a core from the lanes that compute
        sleep "$pace"
        [ $n -eq 1 ] && [ -n "${FOLLOW_SCREEN:-}" ] && screen >"$FOLLOW_SCREEN.$label.start"
    done
    [ -n "${FOLLOW_SCREEN:-}" ] && screen >"$FOLLOW_SCREEN.$label.results"
    sort -u "$TMP/log.$label" >"$TMP/log.$label.u"
    bad=$(grep -E 'STOPPED SHORT|MISSED STOP|LATE' "$TMP/log.$label.u")
    [ -z "$bad" ] || fail "$label: the follower was told off: $bad"
    # every stop logged within ±20 m
    awk '/stopped at/ { n = $NF; sub(/m$/, "", n); v = $(NF - 1) + 0; if (v > 20 || v < -20) { print; bad = 1 } } END { exit bad }' \
        "$TMP/log.$label.u" >"$TMP/far.$label" || fail "$label: a stop further than 20 m from the platform: $(cat "$TMP/far.$label")"
    s=$(screen)
    printf '%s\n' "$s" | grep -Eq 'late 0 .*missed stops 0|late 0  missed stops 0' \
        || fail "$label: the results count late or missed stops"
    # the results table: every stop's error (the "stop m" column) within ±20 m
    printf '%s\n' "$s" | awk '/ stop m / { on = 1; next } on && /^ / && NF >= 4 {
            for (i = 1; i <= NF; i++) if ($i ~ /^[-+][0-9]+$/ && $(i - 1) ~ /^[-+][0-9.]+$/ && $(i-2) ~ /^[0-9.]+$/) {
                v = $i + 0; if (v > 20 || v < -20) { print; bad = 1 } }
            if ($0 ~ /missed/) { print; bad = 1 } } END { exit bad }' >"$TMP/far.$label" \
        || fail "$label: the results table has a stop further than 20 m: $(cat "$TMP/far.$label")"
    echo "$label: $(grep -c 'stopped at' "$TMP/log.$label.u") stops logged, $(grep -c RE-PLAN "$TMP/log.$label.u") re-plans, $n looks"
    $TM send-keys -t cab q
    wait_for "EXITED 0" 10 || fail "$label: q on the results did not exit 0"
    $TM kill-server 2>/dev/null
}

# two drives side by side (a 64x one and an 8x one: the 8x follower has time to spare), each on
# its own tmux server; fails when either does
pair() {
    ( trap '$TM kill-server 2>/dev/null' EXIT; NSERVER=10; follow $1 ) >"$TMP/out.a" 2>&1 &
    a=$!
    ( trap '$TM kill-server 2>/dev/null' EXIT; NSERVER=20; follow $2 ) >"$TMP/out.b" 2>&1 &
    b=$!
    ra=0 rb=0
    wait $a || ra=1
    wait $b || rb=1
    cat "$TMP/out.a" "$TMP/out.b"
    [ $ra = 0 ] && [ $rb = 0 ] || exit 1
}

# the drives: NAME TIME ARGS…  (make test: demo whole at 64x and its last part at 8x,
# Valencia–Cuenca from Valencia to Requena at 64x (two timing points, three stops) and
# Requena–Utiel at 8x, the TTOBench Yizhuang line (13 stops) at 64x, one after the other: side
# by side the followers' reactions slow; make test gives this test a lane of its own;
# FOLLOW_ALL=1 adds Valencia–Cuenca whole at 64x)
DEMO64="demo64 64 --line demo"
DEMO8="demo8 8 --line demo --from 2 --to 3"
VC64="vc64 64 --line valencia-cuenca --from 0 --to Requena"
VC8="vc8 8 --line valencia-cuenca --from Requena --to Utiel"
VCALL="vcall64 64 --line valencia-cuenca"
TTO="tto64 64 --line tests/lines/tto-yizhuang"
if [ -n "${FOLLOW_ONLY:-}" ]; then
    for d in "$DEMO64" "$DEMO8" "$VC64" "$VC8" "$VCALL" "$TTO"; do
        case "$d" in "$FOLLOW_ONLY "*) follow $d ;; esac
    done
else
    follow $DEMO64
    follow $DEMO8
    follow $VC64
    follow $VC8
    follow $TTO
    [ -n "${FOLLOW_ALL:-}" ] && follow $VCALL
fi
echo "cab_follow_rel: ok"
