#!/bin/sh
# The rooms of docs/layout.md as the sources spell them (issue 30, finding 3): in scores/ the
# store's foundations (columns, hash, schema, db) sit below store.c — none includes store.h or
# store_int.h — so the include graph has no circle there; store_* are store.c's alone; the
# plan cache's context and the score plan have their own header (score_plan.h), and the cab
# needs no plan_cache.h.  Reads the sources only (no binary): cheap.
. tests/sh/lib.sh
for f in scores/columns.c scores/hash.c scores/hash.h scores/schema.c scores/schema.h scores/db.c scores/db.h; do
    n=$((n + 1))
    grep -n '#include "store\(_int\)\?\.h"' "$f" && fail "$f includes the store above it"
    n=$((n + 1))
    grep -nE '^[a-zA-Z][^;(]*[ *]store_[a-z0-9_]+\(' "$f" && fail "$f defines a store_* function (store_* live in store.c)"
done
# each file's own prefix: store_* defined in store.c alone (and store_open_* in store_open.c)
for f in scores/*.c src/*.c src/cli/*.c ui/*.c; do
    [ "$f" = scores/store.c ] && continue
    n=$((n + 1))
    grep -nE '^[a-zA-Z][^;(]*[ *]store_[a-z0-9_]+\(' "$f" | grep -v "[ *]$(basename "$f" .c)_[a-z0-9_]*(" \
        && fail "$f defines a store_* function (store_* live in store.c)"
done
n=$((n + 1))
grep -n 'plan_cache_own_table' scores/schema.c && fail "schema.c asks the plan cache about its tables"
n=$((n + 1))
grep -n '#include "../scores/plan_cache.h"' ui/cab.c && fail "ui/cab.c includes plan_cache.h for ScorePlanCtx"
# src/cli/: the store as a command opens it is a file of its own (scores_open.c), not
# cmd_scores.c's; each header declares its own file's functions
n=$((n + 1))
grep -n '^EdStatus scores_open(' src/cli/cmd_scores.c src/cli/cmd_scores_desk.h && fail "scores_open is cmd_scores.c's or declared in the desk's header"
n=$((n + 1))
grep -n 'scores_plot_driver(' src/cli/cmd_scores_desk.h && fail "cmd_scores_desk.h declares cmd_scores_plot.c's scores_plot_driver"
for f in src/cli/cmd_coach.c src/cli/cmd_scores_plot.c; do
    n=$((n + 1))
    grep -n '#include "cmd_scores' "$f" | grep -v "$(basename "$f" .c).h" && fail "$f includes another command's header"
done
# the score parts written once (issue 30, finding 4): parts.h's PARTS_ALL; the store's DDL, the
# tables' column lists, the scores CSV and show's text and run's text are made from it
for f in scores/schema.c scores/columns.c src/cli/cmd_scores.c src/cli/cmd_run.c; do
    n=$((n + 1))
    grep -nE '"[^"]*(fuel|late|early|overspeed|braking|stop|missed|unreached|unfinished)_penalty' "$f" \
        && fail "$f names a score part's column (the parts are parts.h's list)"
    n=$((n + 1))
    grep -nE "[+−] (harsh braking|stop accuracy|missed stops|unreached points)" "$f" \
        && fail "$f names a score part's words (parts.h's titles)"
done
# the Cab's parts are changed by their owners only (issue 30, finding 5; docs/cab.md): no
# assignment to, or copy into, c->run / das / screen / out (the Cab is `c`, in cmd_drive.c `cab`)
# outside cab_run.c, cab_advisory.c, cab_screen.c and cab.c (the others call their functions;
# cab_save.c checks a save in a scratch Cab, `cs`, and hands its parts to their owners)
for part in run:ui/cab_run.c das:ui/cab_advisory.c screen:ui/cab_screen.c out:ui/cab.c; do
    p=${part%%:*} owner=${part#*:}
    for f in ui/*.c src/cli/*.c; do
        [ "$f" = "$owner" ] && continue
        n=$((n + 1))
        grep -nE "\b(c|cab)(->|\.)$p\.[a-z_.0-9]*(\[[^]]*\])? *(=[^=]|\+=|-=|\*=|/=|\|=|&=|\+\+|--)|(snprintf|memset|memcpy|strcpy|vsnprintf)\(&?(c|cab)(->|\.)$p\." "$f" \
            && fail "$f changes the Cab's $p part ($owner's)"
    done
done
# ui/: no circle among the files (issue 30, finding 3): a file and its header are one room; room B
# stands on room A when B's file or header includes A's header, or B's file (comments left out)
# names a function or object that A's file alone defines (ui/cab.c <-> ui/cab_advisory.c was such a
# circle: the advisory on cab.c's helpers, cab.c on the advisory's init and free).  tsort finds a loop.
mkdir "$T/rooms"
for a in ui/*.c ui/*.h; do
    r=$(basename "$a"); r=${r%.[ch]}
    touch "$T/rooms/$r.code"
    case $a in *.c) cc -fpreprocessed -dD -E -P "$a" 2>/dev/null | grep -v '^#define' > "$T/rooms/$r.code" ;; esac
    grep -h '^#include "[a-z_]*\.h"' "$a" | sed 's/^#include "\([a-z_]*\)\.h".*/\1/' >> "$T/rooms/$r.inc"
done
for a in ui/*.c; do
    r=$(basename "$a" .c)
    grep -E '^[a-zA-Z][a-zA-Z0-9_ *]*[ *][a-z_][a-z0-9_]*(\(|\[| =)' "$a" | grep -v '^static' \
        | sed -E 's/^[^=([]*[ *]([a-z_][a-z0-9_]*) *[=([].*/\1/' | sort -u > "$T/rooms/$r.defs"
done
for b in "$T"/rooms/*.code; do
    rb=$(basename "$b" .code)
    echo "$rb $rb"
    for a in "$T"/rooms/*.code; do
        ra=$(basename "$a" .code)
        [ "$ra" = "$rb" ] && continue
        if grep -qx "$ra" "$T/rooms/$rb.inc" || { [ -s "$T/rooms/$ra.defs" ] && grep -qwf "$T/rooms/$ra.defs" "$b"; }; then
            echo "$rb $ra"
        fi
    done
done > "$T/rooms.edges"
n=$((n + 1))
tsort "$T/rooms.edges" > /dev/null 2> "$T/rooms.loop" || fail "ui/ has an include or call circle: $(grep -v 'input contains' "$T/rooms.loop" | sed 's/^tsort: //' | tr '\n' ' ')"
[ "$fails" = 0 ] && echo "layout.sh: $n checks ok" || { echo "layout.sh: $fails failure(s)"; exit 1; }
