#!/bin/sh
# make bench: the leaderboard over 10^5 runs on a PostgreSQL server (bench_scores.c), on a
# throw-away cluster started as the tests start theirs (tests/sh/pg_cluster.sh) and stopped after.
REL=${REL:-build/rel}
T=
. tests/sh/pg_cluster.sh
pg_start || { echo "scores_pg_bench: cannot start a PostgreSQL server" >&2; exit 1; }
"$REL/ecodrive-bench" scores-pg "$PG_URI"
