#!/bin/sh
# What a command writes for the user goes where it is asked, whole, and only where a file may
# go (src/outfile.c, issue 28):
#   8  the temporary file is made with O_EXCL in the target's directory: a link planted at the
#      old guessable name (PATH.tmp<pid>) is not followed, its target not truncated;
#   9  a read-only file is refused (exit 1, kept as it was); --force replaces it and keeps its
#      mode; a replaced file keeps its mode (600 stays 600); a link to a file elsewhere, and a
#      dangling one, are refused (the file elsewhere untouched, nothing made where the link
#      points); --force replaces the link itself; a path in /dev is refused (plot --out
#      /dev/full.svg makes nothing there); /dev/stdout writes to the standard output;
#   6  a FIFO as --trace or export --out is refused at once, never opened (a writer would block
#      until someone reads it), and stays a FIFO;
#   and a failed write (a directory where the file should be) leaves what was there.
set -u
. tests/sh/lib.sh
RUN="--line demo --stock 592 --driver-model coast"
# a hang guard only (no timed assertion): a command that blocks is killed and fails its case
T20="timeout 60"

# --- 8: a link planted at PATH.tmp<pid> (exec keeps the shell's pid: the old name exactly)
echo victim >"$T/victim"
sh -c 'ln -s "$1/victim" "$1/out.csv.tmp$$"; exec "$2" export ttobench --line demo --out "$1/out.csv"' sh "$T" "$E" \
    >/dev/null 2>"$T/err" || fail "8: export with a planted link: $(cat "$T/err")"
[ "$(cat "$T/victim")" = victim ] || fail "8: the planted link's target was written: $(head -c 80 "$T/victim")"
[ -f "$T/out.csv" ] && [ ! -L "$T/out.csv" ] || fail "8: the output is not a regular file: $(ls -l "$T/out.csv")"
ls -a "$T" | grep -q '^\.out\.csv\.tmp' && fail "8: a temporary file was left behind"

# --- 9: read-only, modes, links, /dev
echo mine >"$T/ro.csv"
chmod 444 "$T/ro.csv"
expect_rc 1 "$E" run $RUN --trace "$T/ro.csv"
grep -q "is read-only: not replaced (--force" "$T/err" || fail "9: read-only: $(cat "$T/err")"
[ "$(cat "$T/ro.csv")" = mine ] || fail "9: the read-only file was replaced"
expect_rc 0 "$E" run $RUN --trace "$T/ro.csv" --force
grep -v '^#' "$T/ro.csv" | head -1 | grep -q '^km,pk' || fail "9: --force did not replace the read-only file"
[ "$(stat -c %a "$T/ro.csv")" = 444 ] || fail "9: --force: mode $(stat -c %a "$T/ro.csv"), not 444"
echo x >"$T/own.csv"
chmod 600 "$T/own.csv"
expect_rc 0 "$E" run $RUN --trace "$T/own.csv"
[ "$(stat -c %a "$T/own.csv")" = 600 ] || fail "9: a 600 file became $(stat -c %a "$T/own.csv")"
mkdir "$T/else"
echo theirs >"$T/else/file.csv"
ln -s "$T/else/file.csv" "$T/link.csv"
expect_rc 1 "$E" run $RUN --trace "$T/link.csv"
grep -q "is a symbolic link: not followed" "$T/err" || fail "9: link: $(cat "$T/err")"
[ "$(cat "$T/else/file.csv")" = theirs ] || fail "9: the link's target was replaced"
ln -s "$T/else/nothing.csv" "$T/dangling.csv"
expect_rc 1 "$E" run $RUN --trace "$T/dangling.csv"
[ -e "$T/else/nothing.csv" ] && fail "9: a dangling link made its target"
[ -L "$T/dangling.csv" ] || fail "9: the dangling link was replaced"
expect_rc 0 "$E" run $RUN --trace "$T/link.csv" --force
[ -f "$T/link.csv" ] && [ ! -L "$T/link.csv" ] || fail "9: --force did not replace the link with the file"
[ "$(cat "$T/else/file.csv")" = theirs ] || fail "9: --force wrote through the link"
expect_rc 1 "$E" plot $RUN --out /dev/ecodrive-test-full.svg
[ -e /dev/ecodrive-test-full.svg ] && { rm -f /dev/ecodrive-test-full.svg; fail "9: plot made a file in /dev"; }
grep -q "/dev, /proc or /sys" "$T/err" || fail "9: /dev: $(cat "$T/err")"
expect_rc 1 "$E" run $RUN --trace /dev/full
"$E" run $RUN --trace /dev/stdout >"$T/stdout.csv" 2>"$T/err" || fail "9: --trace /dev/stdout: $(cat "$T/err")"
grep -q '^km,pk' "$T/stdout.csv" || fail "9: --trace /dev/stdout wrote no trace"

# --- 6: FIFOs refused without blocking
mkfifo "$T/fifo" "$T/fifo.json"
expect_rc 1 $T20 "$E" run $RUN --trace "$T/fifo"
grep -q "not a regular file" "$T/err" || fail "6: --trace FIFO: $(cat "$T/err")"
expect_rc 1 $T20 "$E" export ttobench --line demo --out "$T/fifo.json"
[ -p "$T/fifo" ] && [ -p "$T/fifo.json" ] || fail "6: a FIFO was replaced"

# a directory where the trace should go: refused, the directory and its content kept
mkdir "$T/dir.csv"
echo keep >"$T/dir.csv/mine"
expect_rc 1 "$E" run $RUN --trace "$T/dir.csv"
[ "$(cat "$T/dir.csv/mine")" = keep ] || fail "the directory's content changed"
ls -a "$T" | grep -q '^\.dir\.csv\.tmp' && fail "a temporary file was left beside the directory"

[ "$fails" = 0 ] || { echo "outfile.sh: $fails failure(s)" >&2; exit 1; }
echo "outfile.sh: ok"
