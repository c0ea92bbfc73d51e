#!/bin/sh
# Issue 28 (hardening III) through the program: a catalogue of what a hostile tester turned
# against the user, one case a finding (each failed with the binary before the fix):
#   2  no usable data directory (XDG_DATA_HOME a regular file or /dev/null, HOME=/proc) and no
#      --db: `run --driver` exits non-zero with the whole record on stderr as one JSON line, and
#      that line saved as a pending file is recorded (nothing lost);
#   6  importers open without blocking: `import railml FIFO` is refused at once, and a FIFO named
#      line.ini in --out DIR makes DIR foreign (refused), never opened;
#   7  `import --out LINK` (LINK -> an earlier import) is refused: the import it points to is
#      kept whole, the link stays, no .NAME.old-PID is left;
#  10  import errors name the user's input, never the temporary directory (a TTOBench stop at
#      1e-9 m, reported at its JSON path stops.values[1]); a railML name too long is cut at a
#      character's boundary (100 × ñ and 100 × € load, the line's name too), and
#      length="0x1388" is refused, not read as 5000;
#  12  an imported line directory gets the mode of the --out it replaces (0755 stays 0755), a
#      new one the umask's (0755 under umask 022), not mkdtemp's 0700; a relative XDG_DATA_HOME is
#      ignored (the XDG spec: $HOME's is used); ECODRIVE_DB=<a directory> makes no <dir>.pending/
#      beside it (the run waits in the data directory); `batch --rows A-` past the file's jobs is
#      bad usage (exit 2), not exit 0 having run nothing; a row the model refuses (dx = 1e-6) is
#      reported with JOBS.csv:LINE; U+202E, U+FEFF and a C1 control are dropped from railML names;
#      a malformed store URI (sslmode=bogus, %zz, an unknown service=, the database named twice
#      in the path and ?dbname=) is a bad argument (exit 2) with nothing kept pending;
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

# --- 6: FIFOs where an importer reads (a hang guard only: timeout)
mkfifo "$T/in.xml"
n=$((n + 1))
out=$(timeout 60 "$E" import railml "$T/in.xml" --out "$T/o6" 2>&1); rc=$?
[ "$rc" = 1 ] && [ "$out" = "$T/in.xml: not a regular file" ] || fail "6: import railml FIFO: exit $rc: $out"
mkdir "$T/o6b"
mkfifo "$T/o6b/line.ini"
for kind in railml:tests/data/railml/minimal.xml ttobench:tests/data/ttobench/00_reference.json; do
    n=$((n + 1))
    out=$(timeout 60 "$E" import "${kind%%:*}" "${kind#*:}" --out "$T/o6b" 2>&1); rc=$?
    [ "$rc" = 1 ] && echo "$out" | grep -q "is not an earlier import" || fail "6: ${kind%%:*} --out with a FIFO line.ini: exit $rc: $out"
done
[ -p "$T/o6b/line.ini" ] || fail "6: the FIFO in --out was replaced"

# --- 7: --out a link to an earlier import
"$E" import railml tests/data/railml/minimal.xml --out "$T/first" >/dev/null 2>"$T/err" || fail "7: first import: $(cat "$T/err")"
ls "$T/first" >"$T/first.ls"
ln -s "$T/first" "$T/link7"
n=$((n + 1))
out=$("$E" import railml tests/data/railml/minimal.xml --out "$T/link7" 2>&1); rc=$?
[ "$rc" = 1 ] && echo "$out" | grep -q "is a symbolic link" || fail "7: --out LINK: exit $rc: $out"
ls "$T/first" | cmp -s - "$T/first.ls" || fail "7: the import the link points to changed: $(ls "$T/first")"
[ -L "$T/link7" ] || fail "7: the link was replaced"
ls -a "$T" | grep -q '^\.link7\.old-' && fail "7: a .link7.old-PID was left"

# --- 12: modes of an imported line directory
n=$((n + 1))
( umask 022; "$E" import railml tests/data/railml/minimal.xml --out "$T/new12" >/dev/null 2>&1 )
[ "$(stat -c %a "$T/new12")" = 755 ] || fail "12: a new import is mode $(stat -c %a "$T/new12"), not 755 (umask 022)"
mkdir "$T/o12"
chmod 750 "$T/o12"
"$E" import railml tests/data/railml/minimal.xml --out "$T/o12" >/dev/null 2>&1
[ "$(stat -c %a "$T/o12")" = 750 ] || fail "12: a 750 --out became $(stat -c %a "$T/o12")"

# --- 10: errors name the input; names cut whole; no hex
sed '16s/^\( *\)8500.0,/\11e-9, 8500.0,/' tests/data/ttobench/00_reference.json >"$T/stop.json" # stops 0, 1e-9 m, …
n=$((n + 1))
out=$("$E" import ttobench "$T/stop.json" --out "$T/o10" --depart 8:00 2>&1); rc=$?
[ "$rc" = 1 ] && echo "$out" | grep -q "^$T/stop.json:16: stops.values\[1\]: station at km 1e-12 " \
    && ! echo "$out" | grep -q "import-" || fail "10: a stop at 1e-9 m: exit $rc: $out"
long=$(printf 'ñ%.0s' $(seq 100))
sed "s|<name name=\"A\"/>|<name name=\"$long\"/>|" tests/data/railml/minimal.xml >"$T/long.xml"
n=$((n + 1))
"$E" import railml "$T/long.xml" --out "$T/o10b" >/dev/null 2>"$T/err" || fail "10: a long UTF-8 name: $(cat "$T/err")"
# a three-byte character: the line's name (each end's name to 51 bytes) was cut inside one
long=$(printf '€%.0s' $(seq 100))
sed "s|<name name=\"A\"/>|<name name=\"$long\"/>|" tests/data/railml/minimal.xml >"$T/long3.xml"
n=$((n + 1))
"$E" import railml "$T/long3.xml" --out "$T/o10d" >/dev/null 2>"$T/err" || fail "10: a long UTF-8 name (3 bytes a character): $(cat "$T/err")"
grep -qx "name = $(printf '€%.0s' $(seq 17)) – B (railML)" "$T/o10d/line.ini" || fail "10: the line's name: $(grep '^name' "$T/o10d/line.ini")"
sed 's/length="5000"/length="0x1388"/' tests/data/railml/minimal.xml >"$T/hex.xml"
n=$((n + 1))
out=$("$E" import railml "$T/hex.xml" --out "$T/o10c" 2>&1); rc=$?
[ "$rc" = 1 ] && [ "$out" = "$T/hex.xml:6: netElement ne1: length '0x1388' is not a number" ] || fail "10: hex length: exit $rc: $out"

# --- 12: the data directory, ECODRIVE_DB, batch rows
mkdir -p "$T/cwd12" "$T/home12"
n=$((n + 1))
( cd "$T/cwd12" && XDG_DATA_HOME=rel HOME="$T/home12" "$OLDPWD/$E" run --line "$OLDPWD/lines/demo" \
    --stock "$OLDPWD/stock/592" --driver-model coast --driver a >/dev/null 2>&1 )
[ -e "$T/cwd12/rel" ] && fail "12: a relative XDG_DATA_HOME was used: $(ls "$T/cwd12")"
[ -f "$T/home12/.local/share/ecodrive/scores.db" ] || fail "12: with a relative XDG_DATA_HOME the run is not in \$HOME's store"
mkdir "$T/dbdir"
n=$((n + 1))
XDG_DATA_HOME="$T/xdg12" ECODRIVE_DB="$T/dbdir" "$E" run --line demo --driver-model coast --driver a >/dev/null 2>&1
[ -e "$T/dbdir.pending" ] && fail "12: ECODRIVE_DB=<a directory> made $T/dbdir.pending"
ls "$T/xdg12/ecodrive/pending/"*.json >/dev/null 2>&1 || fail "12: ECODRIVE_DB=<a directory>: the run is not kept pending"
printf 'line,stock,script,driver_model,vt,coast_below,brake_rate,dx\ndemo,592,,coast,,,,\ndemo,592,,coast,,,,1e-6\n' >"$T/jobs.csv"
n=$((n + 1))
"$E" batch "$T/jobs.csv" --rows 100001- >"$T/out" 2>"$T/err"; rc=$?
[ "$rc" = 2 ] && grep -q "no job is in the range" "$T/err" || fail "12: batch --rows past the end: exit $rc: $(cat "$T/err")"
n=$((n + 1))
"$E" batch "$T/jobs.csv" >"$T/out" 2>/dev/null
grep -q "\"job\":2,\"error\":\"$T/jobs.csv:3: " "$T/out" || fail "12: dx = 1e-6: $(grep '"job":2' "$T/out" | head -c 200)"

n=$((n + 1))
sed "s|<name name=\"A\"/>|<name name=\"$(printf '\342\200\256Al\357\273\277pha\302\205')\"/>|" tests/data/railml/minimal.xml >"$T/bidi.xml"
"$E" import railml "$T/bidi.xml" --out "$T/o12b" >/dev/null 2>"$T/err" || fail "12: bidi name: $(cat "$T/err")"
[ "$(sed -n 3p "$T/o12b/stations.csv" | cut -d, -f2)" = Alpha ] || fail "12: a railML name keeps its hidden characters: $(sed -n 3p "$T/o12b/stations.csv" | od -c | head -2)"

# --- 12: a malformed store URI is a bad argument (exit 2), nothing kept pending — not a server
# that cannot be reached (exit 3, pending for ever); the database named twice is refused
pgq="postgresql://ecodrive@/eco?host=$T/nosock"
for u in "$pgq&sslmode=bogus|sslmode 'bogus' is not one of" "postgresql://ecodrive@/e%zzco?host=$T/nosock|invalid percent-encoded token" \
    "$pgq&service=nosuch12|service 'nosuch12' is defined neither in" "$pgq&dbname=postgres|the database is named twice, /eco in the path and dbname=postgres"; do
    n=$((n + 1))
    rm -rf "$T/xdg12u"
    XDG_DATA_HOME="$T/xdg12u" PGSERVICEFILE="$T/none.conf" "$E" run --line demo --driver-model coast --driver a --db "${u%%|*}" >/dev/null 2>"$T/err"; rc=$?
    [ "$rc" = 2 ] && grep -q "bad store URI: ${u#*|}" "$T/err" && ! ls "$T/xdg12u/ecodrive/pending/"*.json >/dev/null 2>&1 \
        || fail "12: --db ${u%%|*}: exit $rc: $(head -c 300 "$T/err")"
done
n=$((n + 1))
XDG_DATA_HOME="$T/xdg12u" ECODRIVE_DB="$pgq&sslmode=bogus" "$E" scores leaderboard --line demo >/dev/null 2>"$T/err"; rc=$?
[ "$rc" = 2 ] && grep -q '\$ECODRIVE_DB .*bad store URI' "$T/err" || fail "12: ECODRIVE_DB malformed: exit $rc: $(cat "$T/err")"
# scores checks its URI while it loads the line (uri_check.c): a bad line and a bad URI, both named
n=$((n + 1))
XDG_DATA_HOME="$T/xdg12u" "$E" scores leaderboard --line nosuch12 --db "$pgq&sslmode=bogus" >/dev/null 2>"$T/err"; rc=$?
[ "$rc" = 2 ] && grep -q "line 'nosuch12' not found" "$T/err" && grep -q "bad store URI: sslmode 'bogus'" "$T/err" \
    || fail "12: a bad line and a bad URI: exit $rc: $(cat "$T/err")"
n=$((n + 1))
"$E" scores import "$pgq&sslmode=bogus" --db "$T/imp12.db" >/dev/null 2>"$T/err"; rc=$?
[ "$rc" = 2 ] && [ ! -e "$T/imp12.db" ] || fail "12: scores import a malformed URI: exit $rc: $(cat "$T/err")"
# a service that is defined passes the check (and the server is then merely unreachable: kept pending)
printf '[svc12]\nhost=%s/nosock\n' "$T" >"$T/svc.conf"
n=$((n + 1))
XDG_DATA_HOME="$T/xdg12s" PGSERVICEFILE="$T/svc.conf" "$E" run --line demo --driver-model coast --driver a --db "postgresql:///eco?service=svc12" >/dev/null 2>"$T/err"; rc=$?
[ "$rc" = 3 ] || fail "12: a defined service=: exit $rc: $(cat "$T/err")"

[ "$fails" = 0 ] || { echo "hardening: $fails of $n cases failed" >&2; exit 1; }
echo "hardening: $n cases ok"
