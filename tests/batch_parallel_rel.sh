#!/bin/sh
# Batch across machines (issue 25), the recipe of docs/batch.md run here: a campaign split into
# `batch --rows` shards run by GNU parallel (several workers at once, as on several machines),
# every one recording into one PostgreSQL store (tests/sh/pg_cluster.sh starts a throw-away
# server); the shards' lines merged in job order are one batch's lines byte for byte, and the
# store holds every run once.  Release only: it starts a server.  Without GNU parallel (Debian
# `parallel`; .ci/deps.sh installs it) the test says so and skips.
set -u
. tests/sh/lib.sh
command -v parallel >/dev/null || { echo "batch_parallel_rel.sh: skipped: no GNU parallel (apt-get install parallel)" >&2; exit 0; }
. tests/sh/pg_cluster.sh
export XDG_DATA_HOME="$T/data"
pg_start || { echo "batch_parallel_rel.sh: cannot start a PostgreSQL server" >&2; exit 1; }
J="$T/jobs.csv"
{
    echo "line,stock,script,driver_model,vt,coast_below,brake_rate,dx"
    for vt in 0.75 0.8 0.85 0.9 0.95; do echo "demo,592,,coast,$vt,,,"; done
    for br in 0.4 0.5 0.6; do echo "demo,592,,flatout,,,$br,"; done
    for vt in 0.8 0.9; do echo "test-stop,592,,coast,$vt,,,"; done
} > "$J"
# one batch: the reference
"$E" batch "$J" --jobs 2 --quiet > "$T/one.jsonl" 2>"$T/err" || fail "one batch: $(cat "$T/err")"
[ "$(wc -l < "$T/one.jsonl")" = 10 ] || fail "one batch: $(wc -l < "$T/one.jsonl") lines"
# the recipe: shards of 3 rows, 3 workers at once, each recording into the server
STORE=$(pg_newdb campaign) || fail "createdb campaign"
parallel -j 3 --halt now,fail=1 "'$E' batch '$J' --rows {} --jobs 1 --quiet --driver campaign --db '$STORE' > '$T/shard.{#}.jsonl'" \
    ::: 1-3 4-6 7-9 10- 2>"$T/perr" || fail "parallel: $(cat "$T/perr")"
cat "$T"/shard.*.jsonl | jq -c -s 'sort_by(.job) | .[] | del(.run_id)' > "$T/merged.jsonl" # the store's id: the recorded run's own
[ "$(cat "$T"/shard.*.jsonl | jq -r .run_id | sort -u | grep -c .)" = 10 ] || fail "not 10 runs recorded: $(cat "$T"/shard.*.jsonl | jq -r .run_id | sort -u | head -3)"
jq -c . "$T/one.jsonl" > "$T/one.c.jsonl"
n=$((n + 1))
cmp -s "$T/one.c.jsonl" "$T/merged.jsonl" || { fail "the shards merged are not one batch: $(diff "$T/one.c.jsonl" "$T/merged.jsonl" | head -4)"; }
n=$((n + 1))
runs=$("$E" scores export --db "$STORE" | jq '.runs | length')
[ "$runs" = 10 ] || fail "the store holds $runs runs, not 10"
n=$((n + 1))
"$E" scores check --db "$STORE" >/dev/null 2>"$T/err" || fail "scores check: $(cat "$T/err")"
[ "$fails" = 0 ] && echo "batch_parallel_rel: ok ($n checks; 4 shards on 3 workers into one server = one batch)"
[ "$fails" = 0 ]
