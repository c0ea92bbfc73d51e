#!/bin/sh
# What a command writes for the user goes where it is asked, whole, and never replaces
# something that is not a file (src/outfile.c): a trace or a plan to a FIFO (as /dev/null or
# /dev/stdout would be) is written into it and the FIFO stays a FIFO; through a symbolic link
# it lands in the file the link points to and the link stays; a failed write (a directory
# where the file should be) leaves what was there.
set -u
. tests/sh/lib.sh

# a FIFO: the trace is read from it, and it is still a FIFO afterwards
mkfifo "$T/fifo"
cat "$T/fifo" >"$T/from-fifo" &
reader=$!
expect_rc 0 "$E" run --line demo --stock 592 --driver-model coast --trace "$T/fifo"
# (a FIFO replaced by a file was never opened for writing: its reader would wait for ever)
if [ -p "$T/fifo" ]; then wait $reader; else kill $reader; fail "the FIFO was replaced by $(ls -l "$T/fifo")"; fi
grep -v "^#" "$T/from-fifo" | head -1 | grep -q '^km,pk,station,notch,speed_kmh' || fail "no trace came through the FIFO"
[ "$(wc -l <"$T/from-fifo")" -gt 100 ] || fail "the trace through the FIFO is short: $(wc -l <"$T/from-fifo") lines"

# the same for optimize's plan
mkfifo "$T/plan-fifo"
cat "$T/plan-fifo" >"$T/plan-from-fifo" &
reader=$!
expect_rc 0 "$E" optimize --line demo --stock 592 --out "$T/plan-fifo"
if [ -p "$T/plan-fifo" ]; then wait $reader; else kill $reader; fail "the plan's FIFO was replaced"; fi
grep -q '^km,notch' "$T/plan-from-fifo" || fail "no plan came through the FIFO"

# a symbolic link: the file it points to gets the trace, the link stays a link
mkdir "$T/real"
echo old >"$T/real/trace.csv"
ln -s "$T/real/trace.csv" "$T/link.csv"
expect_rc 0 "$E" run --line demo --stock 592 --driver-model coast --trace "$T/link.csv"
[ -L "$T/link.csv" ] || fail "the link was replaced by a file"
grep -v "^#" "$T/real/trace.csv" | head -1 | grep -q '^km,pk' || fail "the link's target did not get the trace"

# a directory where the trace should go: refused, the directory and its content kept
mkdir "$T/dir.csv"
echo keep >"$T/dir.csv/mine"
expect_rc 1 "$E" run --line demo --stock 592 --driver-model coast --trace "$T/dir.csv"
[ "$(cat "$T/dir.csv/mine")" = keep ] || fail "the directory's content changed"
ls "$T/dir.csv".tmp* >/dev/null 2>&1 && fail "a temporary file was left beside the directory"

[ "$fails" = 0 ] || { echo "outfile.sh: $fails failure(s)" >&2; exit 1; }
echo "outfile.sh: ok"
