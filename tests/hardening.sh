#!/bin/sh
# Issue 28 (hardening III) through the program: a catalogue of what a hostile tester turned
# against the user, one case a finding (each failed with the binary before the fix):
#   2  no usable data directory (XDG_DATA_HOME a regular file or /dev/null, HOME=/proc) and no
#      --db: `run --driver` exits non-zero with the whole record on stderr as one JSON line, and
#      that line saved as a pending file is recorded (nothing lost);
set -u
. tests/sh/lib.sh
unset ECODRIVE_DB

# --- 2: no run lost without a data directory
: >"$T/a-file"
for env in "XDG_DATA_HOME=$T/a-file" "XDG_DATA_HOME=/dev/null" "XDG_DATA_HOME= HOME=/proc"; do
    n=$((n + 1))
    env $env "$E" run --line demo --driver-model coast --driver "Lost Not" >/dev/null 2>"$T/err"
    rc=$?
    [ "$rc" != 0 ] || fail "2 ($env): exit 0 with the run neither stored nor pending"
    grep -c '^{"format":"ecodrive-pending-run"' "$T/err" | grep -qx 1 \
        || fail "2 ($env): no one-line JSON record on stderr: $(head -c 400 "$T/err")"
done
# the last record, kept by hand as the message says, is recorded the next time the store opens
mkdir -p "$T/db.pending"
id=$(grep '^{"format"' "$T/err" | sed -n 's/.*"id":"\([0-9a-f]*\)".*/\1/p')
grep '^{"format"' "$T/err" >"$T/db.pending/$id.json"
n=$((n + 1))
"$E" scores export --db "$T/db" 2>"$T/err2" | grep -q "\"id\":\"$id\"" \
    || fail "2: the printed record, kept as a pending file, is not recorded: $(head -c 300 "$T/err2")"

[ "$fails" = 0 ] || { echo "hardening: $fails of $n cases failed" >&2; exit 1; }
echo "hardening: $n cases ok"
