#!/bin/sh
# make bench: the leaderboard over 10^5 runs on a PostgreSQL server (bench_scores.c,
# `ecodrive-bench scores-pg URI`), on a throw-away cluster started as the tests start theirs
# (tests/sh/pg_cluster.sh) and stopped after.  A figure, not a test: a missed target or a
# server that does not start is said, and the other benchmarks still run (exit 0).
REL=${REL:-build/rel}
T=
. tests/sh/pg_cluster.sh
if ! pg_start; then
    echo "scores (PostgreSQL): not measured: cannot start a PostgreSQL server" >&2
    exit 0
fi
"$REL/ecodrive-bench" scores-pg "$PG_URI" || echo "scores (PostgreSQL): target missed or an error (above)"
exit 0
