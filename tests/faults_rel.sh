#!/bin/sh
# Printed against stored under faults (issue 28; release lane): every run a command reported
# (its run_id on stdout, or its whole record on stderr) is in the store after the faults are
# gone and the store is opened once more (the pending runs drained, the printed records saved as
# the message says).  One table row a fault:
#   kill     SIGKILL at random moments of 30 recording runs
#   stop     a lock holder stopped with SIGSTOP inside BEGIN IMMEDIATE (python3's sqlite3; the
#            row is skipped without it) while a batch of 12 jobs and 4 runs record
#   full     the store on a full tmpfs (root only): runs kept pending in the data directory; the
#            data directory on it too: the record printed on stderr
#   ro       the store on a read-only tmpfs (root only)
#   datadir  no usable data directory (XDG_DATA_HOME a regular file) and no --db
# "lost" must be 0 in every row.
set -u
. tests/sh/lib.sh
unset ECODRIVE_DB
export XDG_DATA_HOME="$T/xdg"
RUN="run --line demo --driver-model coast --json"
: >"$T/printed"
table="fault    printed  stored  lost"

# take what a command reported: the run_id on stdout, a record line on stderr (kept as the
# message says: in DB.pending/ID.json, DB the store it names)
took() { # stdout-file stderr-file
    sed -n 's/.*"run_id":"\([0-9a-f]*\)".*/\1/p' "$1" >>"$T/printed"
    grep '^{"format":"ecodrive-pending-run"' "$2" 2>/dev/null | while IFS= read -r rec; do
        id=$(echo "$rec" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/')
        echo "$id" >>"$T/printed"
        echo "$rec" >>"$T/lost-lines"
    done
    grep -o '"run_id":"[0-9a-f]*"' "$1" >/dev/null 2>&1 || true
}

# the row: printed ids of this fault ($T/printed since mark) against the store's
row() { # name db
    "$E" scores check --db "$2" >/dev/null 2>"$T/check.err" || fail "$1: scores check: $(cat "$T/check.err")"
    "$E" scores export --db "$2" 2>/dev/null | grep -o '"id":"[0-9a-f]*"' | cut -d'"' -f4 | sort -u >"$T/stored"
    tail -n +"$mark" "$T/printed" | sort -u >"$T/p.now"
    p=$(wc -l <"$T/p.now")
    lost=$(comm -23 "$T/p.now" "$T/stored" | wc -l)
    s=$(comm -12 "$T/p.now" "$T/stored" | wc -l)
    table="$table
$(printf '%-8s %7d %7d %5d' "$1" "$p" "$s" "$lost")"
    [ "$lost" = 0 ] || fail "$1: $lost printed runs are not in the store: $(comm -23 "$T/p.now" "$T/stored" | head -3)"
    mark=$(($(wc -l <"$T/printed") + 1))
}
mark=1

# --- kill
DB="$T/kill.db"
k=0
while [ $k -lt 30 ]; do
    "$E" $RUN --driver killed --db "$DB" >"$T/o.$k" 2>"$T/e.$k" &
    pid=$!
    ms=$(( $(od -An -N2 -tu2 /dev/urandom) % 400 ))
    sleep "$(printf '0.%03d' "$ms")"
    kill -9 $pid 2>/dev/null
    wait $pid 2>/dev/null
    took "$T/o.$k" "$T/e.$k"
    k=$((k + 1))
done
row kill "$DB"

# --- stop: a lock holder stopped inside its write transaction
DB="$T/stop.db"
"$E" $RUN --driver first --db "$DB" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"
if command -v python3 >/dev/null 2>&1; then
    python3 -c "
import os, signal, sqlite3, sys
c = sqlite3.connect(sys.argv[1], isolation_level=None)
c.execute('BEGIN IMMEDIATE')
os.kill(os.getpid(), signal.SIGSTOP)
c.execute('COMMIT')" "$DB" &
    holder=$!
    sleep 1
    printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\n' >"$T/jobs.csv"
    i=0; while [ $i -lt 12 ]; do echo "demo,592,,coast,,,," >>"$T/jobs.csv"; i=$((i + 1)); done
    t0=$(date +%s)
    "$E" batch "$T/jobs.csv" --jobs 1 --driver stopped --db "$DB" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"
    [ "$(grep -c '"run_id"' "$T/o")" = 12 ] || fail "stop: the batch reported $(grep -c '"run_id"' "$T/o") of 12 runs: $(head -c 300 "$T/e")"
    t1=$(date +%s)
    i=0; while [ $i -lt 4 ]; do "$E" $RUN --driver stopped --db "$DB" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"; i=$((i + 1)); done
    t2=$(date +%s)
    echo "# stop: the batch of 12 jobs took $((t1 - t0)) s, 4 runs $((t2 - t1)) s behind a stopped lock holder"
    kill -CONT $holder; wait $holder
    row stop "$DB"
else
    echo "faults_rel.sh: SKIP the stop row: no python3 to hold a lock"
fi

# --- full, ro: a tmpfs (root only)
F="$T/fs"
mkdir "$F"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=2m tmpfs "$F" 2>/dev/null; then
    trap 'umount "$F" 2>/dev/null; rm -rf "$T"' EXIT
    "$E" $RUN --driver first --db "$F/full.db" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"
    dd if=/dev/zero of="$F/fill" bs=4k 2>/dev/null
    i=0; while [ $i -lt 5 ]; do "$E" $RUN --driver full --db "$F/full.db" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"; i=$((i + 1)); done
    # the data directory on the full disk too: nothing can be kept, the record is printed
    i=0; while [ $i -lt 3 ]; do
        XDG_DATA_HOME="$F/xdg" "$E" $RUN --driver fuller --db "$F/full.db" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"
        i=$((i + 1))
    done
    rm -f "$F/fill"
    mkdir -p "$F/full.db.pending" && [ -s "$T/lost-lines" ] && while IFS= read -r rec; do
        id=$(echo "$rec" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/'); echo "$rec" >"$F/full.db.pending/$id.json"; done <"$T/lost-lines"
    : >"$T/lost-lines"
    row full "$F/full.db"
    "$E" $RUN --driver first --db "$F/ro.db" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"
    mount -o remount,ro "$F"
    i=0; while [ $i -lt 5 ]; do "$E" $RUN --driver ro --db "$F/ro.db" >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"; i=$((i + 1)); done
    mount -o remount,rw "$F"
    row ro "$F/ro.db"
    umount "$F"
else
    echo "faults_rel.sh: SKIP the full and ro rows: they need root to mount a tmpfs"
fi

# --- datadir: XDG_DATA_HOME a regular file, no --db
: >"$T/a-file"
i=0; while [ $i -lt 3 ]; do XDG_DATA_HOME="$T/a-file" "$E" $RUN --driver nodir >"$T/o" 2>"$T/e"; took "$T/o" "$T/e"; i=$((i + 1)); done
DB="$T/xdg/ecodrive/scores.db" # where the user keeps them once the directory is usable
mkdir -p "$DB.pending"
[ -s "$T/lost-lines" ] && while IFS= read -r rec; do
    id=$(echo "$rec" | sed 's/.*"id":"\([0-9a-f]*\)".*/\1/'); echo "$rec" >"$DB.pending/$id.json"; done <"$T/lost-lines"
row datadir "$DB"

echo "$table"
[ "$fails" = 0 ] || { echo "faults_rel.sh: $fails failure(s)" >&2; exit 1; }
echo "faults_rel.sh: ok"
