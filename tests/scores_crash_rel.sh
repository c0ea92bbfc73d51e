#!/bin/sh
# Crash safety and concurrency through the real CLI (release only: slow).
# 1. Two processes record into the same new store at once: nothing is lost.
# 2. Writers killed with SIGKILL at random moments (while simulating, scoring or
#    writing): afterwards the store passes `scores check` (PRAGMA integrity_check,
#    every run whole: its timing points and events all there) and later runs record.
set -u
. tests/sh/lib.sh
DB="$T/scores.db"

writer() { # driver count
    i=0
    while [ $i -lt "$2" ]; do
        "$E" run --line demo --driver-model coast --driver "$1" --db "$DB" >/dev/null 2>>"$T/err.$1" || echo "run $i failed" >>"$T/err.$1"
        i=$((i + 1))
    done
}
writer "Ana O'Neil" 20 &
a=$!
writer "Núñez Ñandú" 20 &
b=$!
wait $a $b
for d in "Ana O'Neil" "Núñez Ñandú"; do
    [ -s "$T/err.$d" ] && fail "writer $d: $(head -3 "$T/err.$d")"
    n=$("$E" scores history --driver "$d" --db "$DB" | head -1)
    [ "$n" = "History of $d — 20 runs" ] || fail "concurrent writers: $d: '$n', expected 20 runs"
done

killed=0
k=0
while [ $k -lt 25 ]; do
    "$E" run --line valencia-aranjuez --driver-model coast --driver "killed" --db "$DB" >/dev/null 2>&1 &
    pid=$!
    ms=$(( $(od -An -N1 -tu1 /dev/urandom) % 40 ))
    sleep "0.0$(printf '%02d' "$ms")" 2>/dev/null || sleep 0.05
    kill -9 $pid 2>/dev/null && killed=$((killed + 1))
    wait $pid 2>/dev/null
    k=$((k + 1))
done
out=$("$E" scores check --db "$DB") || fail "after $killed SIGKILLs: $out"
echo "$out" | grep -q '^ok: ' || fail "check: $out"
"$E" run --line demo --driver-model coast --driver "after" --db "$DB" >/dev/null || fail "recording after the crashes"
"$E" scores check --db "$DB" >/dev/null || fail "check after the crashes and a new run"
survivors=$("$E" scores history --driver killed --db "$DB" | head -1)
echo "scores_crash_rel.sh: $killed writers killed; $survivors; $out"
[ "$fails" = 0 ] || { echo "scores_crash_rel.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_crash_rel.sh: ok"
