#!/bin/sh
# The debrief (issue 15, finding 8), driven for real inside tmux (release build only).
#   1  demo line driven to the end (power, brake into Los Tejares, then on at 64x): the results
#      screen shows the score broken down as `scores show` lists it, the biggest loss against
#      the plan in words, every timing point with its section's time and fuel against the
#      plan; the speed graph has the plan's speed over the driver's (legend); `scores show RUN`
#      prints the same sections and loss; `plot RUN` writes a PNG, a bad id exits 1 with a message.
#   2  valencia-cuenca ended at once (q r) at 80x24: its 13 timing points do not fit, every one
#      is reached by scrolling (Down, PgDn, End), Home brings the first back.
# CAB_DEBRIEF_CAPTURE=DIR keeps the screens (for the notes).
TMUX_NAME=ecodrive-debrief
. tests/sh/tmux.sh
shot() { [ -n "${CAB_DEBRIEF_CAPTURE:-}" ] && $TM capture-pane -p -t cab > "$CAB_DEBRIEF_CAPTURE/$1.txt"; return 0; }
start() { # start COLS ROWS ARGS...
    c=$1 r=$2
    shift 2
    next_server
    $TM new-session -d -s cab -x "$c" -y "$r" -c "$PWD" \
        "env XDG_DATA_HOME=$TMP/data XDG_CACHE_HOME=$TMP/cache LANG=C.UTF-8 $BIN drive --db $TMP/s.db --driver tester $*; echo EXITED \$?; sleep 60"
}

# ---- 1: demo to the end ----
start 100 30
wait_for "ready at Villanueva" 10 || fail "the cab did not start"
keys Space
wait_for "PAUSED" || fail "pause not shown"
keys 6 n
wait_for "OVERSPEED" || fail "no first advice"
keys n
wait_for "braking point ahead" || fail "skip did not stop before the braking point"
keys Space
wait_for "BRAKE NOW" 5 || fail "no BRAKE NOW"
keys Space b b b b b
wait_for "BRAKE -2.5" || fail "brake not shown"
keys n n n n
wait_for "stopped at Los Tejares del Monte" || fail "did not stop at Los Tejares"
keys 6 n + + + Space
wait_for "RESULTS" 60 || fail "no results screen at the end of the line"
wait_for "recorded as overran" 10 || fail "the run was not recorded (as overran: notch 6 through the terminus, issue 27)"
shot demo-100x30
S=$($TM capture-pane -p -t cab)
for w in "score -?[0-9.]+ = base 100\.0 \+ fuel bonus [0-9.]+ - fuel [0-9.]+ " "- overspeed [0-9.]+" \
         "- missed stops [0-9.]+" "- 0: (late|early)," "unreached points" "not finished" "vs the plan, [0-9.]+ l\)" \
         "biggest loss: \+[0-9.]+ l between (Villanueva de Prácticas|Los Tejares del Monte|Peñarroble) and" \
         "timing point +km +delay +stop m +time +\+-plan +fuel l +\+-plan"; do
    echo "$S" | grep -Eq -- "$w" || fail "results: '$w' missing"
done
for p in "Villanueva de Prácticas" "Los Tejares del Monte" "Peñarroble" "Puerto de Ensayo"; do
    echo "$S" | grep -q "^ $p " || fail "timing point $p not listed"
done
# a section's line: time, time against the plan, fuel, fuel against the plan, what differed
echo "$S" | grep -Eq '^ Los Tejares del Monte +6\.5 +[-+]?[0-9.]+ +[-+]?[0-9]+ +[0-9]+:[0-9]{2} +[-+]?[0-9]+s +[0-9]+\.[0-9]{2} +[-+]?[0-9]+\.[0-9]{2}  [a-z(]' \
    || fail "no section line for Los Tejares del Monte"
keys Tab
wait_for "speed and maximum speed.*- - plan speed" || fail "no plan speed over the driver's on the speed graph"
shot demo-speed
keys q
wait_for "EXITED 0" || fail "q on the results did not exit 0"

id=$("$BIN" scores export --db "$TMP/s.db" | grep -o '"id":"[0-9a-f]*"' | tail -1 | cut -d'"' -f4)
[ -n "$id" ] || fail "no run in the store"
"$BIN" scores show "$(echo "$id" | cut -c1-8)" --db "$TMP/s.db" >"$TMP/show" || fail "scores show failed"
grep -Eq "^sections +against the reference plan" "$TMP/show" || fail "scores show: no sections against the plan"
grep -Eq "^  Los Tejares del Monte - Peñarroble +[0-9]+:[0-9]{2}:[0-9]{2} +[0-9]+:[0-9]{2}:[0-9]{2} +[-+][0-9]+ s" "$TMP/show" \
    || fail "scores show: no section line"
grep -Eq "^biggest loss +\+[0-9.]+ l between " "$TMP/show" || fail "scores show: no biggest loss"
"$BIN" plot "$(echo "$id" | cut -c1-8)" --db "$TMP/s.db" --out "$TMP/run.png" >"$TMP/plot" || fail "plot RUN failed"
[ "$(head -c 8 "$TMP/run.png" | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] || fail "plot RUN: not a PNG"
grep -q "wrote $TMP/run.png (4 graphs, run ${id%"${id#????????}"}" "$TMP/plot" || fail "plot RUN: $(cat "$TMP/plot")"
"$BIN" plot abcdef012345 --db "$TMP/s.db" --out "$TMP/x.png" 2>"$TMP/err"
[ $? = 1 ] || fail "plot with a bad run id: not exit 1"
grep -q "no run abcdef012345" "$TMP/err" || fail "plot with a bad run id: message '$(cat "$TMP/err")'"
[ -e "$TMP/x.png" ] && fail "plot with a bad run id wrote a file"
"$BIN" plot "$id" --script x.csv --db "$TMP/s.db" --out "$TMP/x.png" 2>/dev/null
[ $? = 2 ] || fail "plot RUN with --script: not exit 2"

# ---- 2: valencia-cuenca's 13 timing points at 80x24 ----
start 80 24 --line valencia-cuenca
wait_for "ready at Valencia" 20 || fail "the cab did not start on valencia-cuenca"
keys q
wait_for "Quit this run" || fail "no quit confirmation"
keys r
wait_for "RESULTS" 10 || fail "q r: no results"
wait_for "recorded as aborted" 20 || fail "q r: not recorded"
wait_for "^ timing points 1-[45] of 13 " 2 || fail "no 'timing points 1-N of 13' heading: they do not fit"
$TM capture-pane -p -t cab | grep -q "^ Cuenca " && fail "Cuenca shown at once at 80x24: nothing to scroll"
shot valencia-80x24-top
: >"$TMP/seen"
for k in Down Down Down NPage NPage NPage End; do
    $TM capture-pane -p -t cab >>"$TMP/seen"
    keys "$k"
    sleep 0.2
done
$TM capture-pane -p -t cab >>"$TMP/seen"
shot valencia-80x24-end
for p in "Valencia Sant Isidre" Aldaia Cheste "Buñol" "Siete Aguas" Requena Utiel Camporrobles Villora \
         "Carboneras de Guadazaón" "Cañada del Hoyo" "Los Palancares" Cuenca; do
    grep -q "^ $p " "$TMP/seen" || fail "timing point $p never shown while scrolling"
done
$TM capture-pane -p -t cab | grep -q "^ Valencia Sant Isidre " && fail "End did not scroll the first point away"
keys Home
wait_for "^ Valencia Sant Isidre " 2 || fail "Home did not bring the first point back"
keys q
wait_for "EXITED 0" || fail "q did not exit 0"
echo "cab_debrief_rel: ok"
