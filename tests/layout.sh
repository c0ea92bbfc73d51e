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
[ "$fails" = 0 ] && echo "layout.sh: $n checks ok" || { echo "layout.sh: $fails failure(s)"; exit 1; }
