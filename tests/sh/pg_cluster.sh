# tests/sh/pg_cluster.sh — a throw-away PostgreSQL server for the tests and the bench
# (sourced): pg_start makes a cluster (initdb) in a new temporary directory and starts it
# (pg_ctl) on a Unix socket there, no TCP; as root it runs as the user postgres
# (runuser), the directory chowned to it.  PG_URI is then a store URI on a fresh
# database; pg_newdb NAME makes another and prints its URI.  pg_stop stops the server
# (pg_start arranges it on exit), pg_down / pg_up stop and start it again keeping its data.
# The binaries: the newest /usr/lib/postgresql/*/bin (Debian's postgresql; .ci/deps.sh
# installs it); without them pg_start fails — a test does not skip.
PG_BIN=$(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -1)
PG_DIR=
PG_URI=

# run a server binary as the cluster's owner, from / (a clone in a private directory — root's
# home, a mktemp -d — is no directory postgres may enter: "could not change directory")
pg_as() {
    if [ "$(id -u)" = 0 ]; then
        (cd / && runuser -u postgres -- "$@")
    else
        "$@"
    fi
}

pg_up() {
    pg_as "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -l "$PG_DIR/log" -w -t 30 \
        -o "-c listen_addresses= -k $PG_DIR -c fsync=off -c max_connections=40 -c shared_buffers=32MB" \
        start >/dev/null
}

pg_down() {
    [ -n "$PG_DIR" ] && [ -d "$PG_DIR/data" ] && pg_as "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -m fast -w stop >/dev/null 2>&1
    return 0
}

pg_stop() {
    [ -n "$PG_DIR" ] || return 0
    pg_as "$PG_BIN/pg_ctl" -D "$PG_DIR/data" -m immediate -w stop >/dev/null 2>&1
    rm -rf "$PG_DIR"
    PG_DIR=
}

pg_newdb() {
    pg_as "$PG_BIN/createdb" -h "$PG_DIR" -U ecodrive "$1" || return 1
    echo "postgresql://ecodrive@/$1?host=$PG_DIR"
}

pg_start() {
    if [ -z "$PG_BIN" ] || [ ! -x "$PG_BIN/initdb" ] || [ ! -x "$PG_BIN/pg_ctl" ]; then
        echo "pg_cluster: no initdb/pg_ctl under /usr/lib/postgresql/*/bin (run: sh .ci/deps.sh as root)" >&2
        return 1
    fi
    PG_DIR=$(mktemp -d /tmp/ecodrive-pg-XXXXXX) || return 1
    # stopped on exit, also when a step below fails or the script is killed (a reader of its
    # output gone: SIGPIPE) — a signal's exit runs the EXIT trap
    trap 'pg_stop; rm -rf "$T"' EXIT
    trap 'exit 129' HUP
    trap 'exit 130' INT
    trap 'exit 141' PIPE
    trap 'exit 143' TERM
    [ "$(id -u)" = 0 ] && chown postgres "$PG_DIR"
    chmod 700 "$PG_DIR"
    if ! pg_as "$PG_BIN/initdb" -D "$PG_DIR/data" -U ecodrive -A trust -E UTF8 --locale=C.UTF-8 >"$PG_DIR/initdb.log" 2>&1; then
        echo "pg_cluster: initdb failed: $(tail -3 "$PG_DIR/initdb.log")" >&2
        return 1
    fi
    if ! pg_up; then
        echo "pg_cluster: the server did not start: $(tail -3 "$PG_DIR/log")" >&2
        return 1
    fi
    PG_URI=$(pg_newdb ecodrive) || return 1
}
