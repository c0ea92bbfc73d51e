#!/bin/sh
# ecodrive plot: the four results graphs to PNG, SVG and PDF, from a virtual driver,
# a driving script and a trace; bad arguments exit 2, bad data exit 1.  cairo, ICU and libxml2 are
# not mapped at the program's start (src/dynlib.c loads each when a figure, a name check or a
# railML file needs it), and the figures are still drawn.
set -u
. tests/sh/lib.sh
TMP=$T
fail() { echo "FAIL: $*"; exit 1; }
lsan_ignore_fontconfig
case $(head -c 2 "$E") in
'#!') ;; # a wrapper script (valgrind): not an ELF file to ask
*) ldd "$E" | grep -E 'libcairo|libicu|libxml2' && fail "linked at start: $(ldd "$E" | grep -E 'libcairo|libicu|libxml2' | tr '\n' ' ')" ;;
esac
$E plot --line demo --stock 592 --driver-model coast --out "$TMP/a.png" >/dev/null || fail "png from a driver"
[ "$(head -c 8 "$TMP/a.png" | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] || fail "not a PNG"
$E plot --line demo --stock 592 --driver-model flatout --out "$TMP/a.svg" >/dev/null || fail "svg"
grep -q "<svg" "$TMP/a.svg" || fail "not an SVG"
$E run --line demo --stock 592 --driver-model coast --trace "$TMP/t.csv" >/dev/null || fail "run --trace"
$E plot --line demo --stock 592 --trace "$TMP/t.csv" --out "$TMP/a.pdf" >/dev/null || fail "pdf from a trace"
[ "$(head -c 4 "$TMP/a.pdf")" = "%PDF" ] || fail "not a PDF"
printf 'km,notch\n0,6\n5,0\n6,-3\n6.5,6\n15,-2\n16,6\n19.4,-3\n' >"$TMP/s.csv"
$E plot --line demo --stock 592 --script "$TMP/s.csv" --out "$TMP/s.png" | grep -q "4 graphs" || fail "script"
$E plot --line demo --stock 592 --out "$TMP/x.png" 2>/dev/null; [ $? = 2 ] || fail "no run source: exit 2"
$E plot --line demo --stock 592 --driver-model coast --out "$TMP/x.gif" 2>/dev/null; [ $? = 2 ] || fail "bad extension: exit 2"
$E plot --line demo --stock 592 --driver-model coast --trace "$TMP/t.csv" --out "$TMP/x.png" 2>/dev/null
[ $? = 2 ] || fail "two run sources: exit 2"
printf 'km,speed_kmh\n0,1\n' >"$TMP/bad.csv"
$E plot --line demo --stock 592 --trace "$TMP/bad.csv" --out "$TMP/x.png" 2>"$TMP/err"; [ $? = 1 ] || fail "bad trace: exit 1"
grep -q "bad.csv:1: missing column" "$TMP/err" || fail "bad trace: FILE:LINE message ($(cat "$TMP/err"))"
$E drive --time 3 2>/dev/null; [ $? = 2 ] || fail "drive --time 3: exit 2"
$E drive --help | grep -q -- "--driver NAME" || fail "drive --help"
echo "cab_plot: ok"
