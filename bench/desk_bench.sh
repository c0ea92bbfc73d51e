#!/bin/sh
# make bench (issue 27): the trainer's desk as a trainer feels it — each command run as a user
# runs it, process start included, wall time and peak RSS of the whole process
# (/usr/bin/time -f '%e %M %U %S': wall, peak RSS, and the CPU time, which a loaded machine
# stretches less), the first run and the median of the repeats — on 10^5 runs (200
# drivers, all on demo: bench/report_store.sh DB 50000), in SQLite and on a PostgreSQL server
# (the same rows copied in by `scores export --to`; tests/sh/pg_cluster.sh).  Beside it the process start
# alone (`scores leaderboard --help`) and the leaderboard's inner query (ecodrive-bench scores,
# printed by make bench before this).  Targets: leaderboard <= 50 ms and <= 30 MB, hash <= 1 s,
# report of the line <= 1 s.  A figure, never a stop of make bench (exit 0).
# DESK_STORE=FILE keeps the generated store between runs (it takes ~1 min to make).
REL=${REL:-build/rel}
E=$REL/ecodrive
REPEAT=${REPEAT:-5}
T=$(mktemp -d /tmp/ecodrive-desk-bench-XXXXXX)
export XDG_CACHE_HOME="$T/cache"
DB=${DESK_STORE:-$T/desk.db}
if [ ! -e "$DB" ]; then
    ECODRIVE=$E sh bench/report_store.sh "$DB" 50000 >/dev/null || { echo "desk: cannot make the store" >&2; exit 0; }
fi
# the store's pages written out first: a store just made or copied has its file's pages dirty, and
# the first command that commits (the drivers' names marked once, docs/scores.md) would time
# their writeback (0.28 s for a copy of the 525 MB store), not itself
sync "$DB"
echo "desk: load $(cut -d' ' -f1-3 /proc/loadavg), $(sqlite3 "$DB" 'SELECT count(*) FROM runs') runs in $DB"

# timed LABEL CMD...: first run, then REPEAT more; prints wall and peak RSS
timed() {
    label=$1
    shift
    /usr/bin/time -f '%e %M %U %S' -o "$T/t" "$@" >/dev/null 2>"$T/err" || { echo "desk: $label failed: $(head -c 200 "$T/err")"; return; }
    first=$(cat "$T/t")
    : >"$T/all"
    k=0
    while [ $k -lt "$REPEAT" ]; do
        /usr/bin/time -f '%e %M %U %S' -o "$T/t" "$@" >/dev/null 2>&1
        cat "$T/t" >>"$T/all"
        k=$((k + 1))
    done
    if [ "$REPEAT" = 0 ]; then
        echo "$first" | awk -v l="$label" '{ printf "desk: %-40s once %6.0f ms %5.1f MB (cpu %5.0f ms)\n", l, $1 * 1000, $2 / 1024, ($3 + $4) * 1000 }'
        return
    fi
    med=$(sort -n "$T/all" | awk -v n="$REPEAT" 'NR == int((n + 1) / 2) { print }')
    echo "$first" "$med" | awk -v l="$label" '{ printf "desk: %-40s first %6.0f ms %5.1f MB (cpu %5.0f ms); repeated (median of %d) %6.0f ms %5.1f MB (cpu %5.0f ms)\n", l, $1 * 1000, $2 / 1024, ($3 + $4) * 1000, '"$REPEAT"', $5 * 1000, $6 / 1024, ($7 + $8) * 1000 }'
}

timed "process start (--help)" "$E" scores leaderboard --help
timed "leaderboard --line demo" "$E" scores leaderboard --line demo --db "$DB"
timed "leaderboard --line demo --json" "$E" scores leaderboard --line demo --json --db "$DB"
timed "history --driver 'driver 007'" "$E" scores history --driver "driver 007" --db "$DB"
REPEAT=1 timed "hash" "$E" scores hash --db "$DB"
REPEAT=1 timed "report --line demo --driver 'driver 007'" "$E" scores report --line demo --driver "driver 007" --db "$DB"
REPEAT=1 timed "report --line demo (every driver)" "$E" scores report --line demo --db "$DB"
# a class of five trainees (the store's own table: no run and no hash changes)
"$E" scores class add bench "driver 001" "driver 002" "driver 003" "driver 004" "driver 005" --db "$DB" >/dev/null
timed "leaderboard --line demo --class bench" "$E" scores leaderboard --line demo --class bench --db "$DB"
REPEAT=1 timed "report --line demo --class bench (5 drivers)" "$E" scores report --line demo --class bench --db "$DB"

# the same rows on a server
. tests/sh/pg_cluster.sh
if ! pg_start; then
    echo "desk (PostgreSQL): not measured: cannot start a PostgreSQL server"
    rm -rf "$T"
    exit 0
fi
# the rows copied in as a trainer restores a backup onto the depot (scores export --to): value by
# value, so the two hashes must agree (a CSV load through sqlite3 would round the reals to 15 digits)
REPEAT=0 timed "export --to postgresql://… (10^5 runs)" "$E" scores export --to "$PG_URI" --db "$DB"
echo "desk (PostgreSQL): $(pg_as "$PG_BIN/psql" -tA -d "$PG_URI" -c 'SELECT count(*) FROM runs') runs copied in"
timed "PG leaderboard --line demo" "$E" scores leaderboard --line demo --db "$PG_URI"
timed "PG history --driver 'driver 007'" "$E" scores history --driver "driver 007" --db "$PG_URI"
REPEAT=1 timed "PG report --line demo --driver 'driver 007'" "$E" scores report --line demo --driver "driver 007" --db "$PG_URI"
REPEAT=0 timed "PG report --line demo (every driver)" "$E" scores report --line demo --db "$PG_URI"
REPEAT=1 timed "PG hash" "$E" scores hash --db "$PG_URI"
h1=$("$E" scores hash --db "$DB")
h2=$("$E" scores hash --db "$PG_URI")
echo "desk: scores hash SQLite $h1, PostgreSQL $h2 ($([ "$h1" = "$h2" ] && echo equal || echo DIFFERENT))"
pg_stop
rm -rf "$T"
exit 0
