#!/bin/sh
# tools/mkman.sh BIN OUTDIR — the man pages ecodrive(1) and ecodrive-COMMAND(1), generated from
# the program's own --help (the text the option tables print: one source for both), so a page
# never says what the program does not.  The layout every help shares (setup_print_help):
# "usage:" lines, a description, option lines "  --opt ARG   what", headings ending in ":",
# an "Exit status:" paragraph, an "Example:" block.  The date is the last commit's (or
# $SOURCE_DATE_EPOCH), so the same sources give the same pages.
set -eu
BIN=$1 OUT=$2
mkdir -p "$OUT"
ver=$("$BIN" --version | head -1 | sed 's/^ecodrive //')
if [ -n "${SOURCE_DATE_EPOCH:-}" ]; then date=$(date -u -d "@$SOURCE_DATE_EPOCH" +%Y-%m-%d)
else date=$(git log -1 --format=%cs 2>/dev/null || date -u +%Y-%m-%d); fi

# roff of a help text on stdin: NAME from $1 (page name) and $2 (summary)
torof() {
    awk -v page="$1" -v summary="$2" -v ver="$ver" -v date="$date" '
    function esc(s) { gsub(/\\/, "\\e", s); gsub(/-/, "\\-", s); sub(/^[.\047]/, "\\\\\\&&", s); return s }
    function flush() { if (para != "") { print ".PP"; print esc(para); para = "" } }
    BEGIN {
        up = toupper(page)
        printf ".TH \"%s\" 1 \"%s\" \"ecodrive %s\" \"ecodrive manual\"\n", up, date, ver
        print ".SH NAME"; print esc(page) " \\- " esc(summary)
        sect = "synopsis"; print ".SH SYNOPSIS"
    }
    sect == "synopsis" && /^(usage: |       )ecodrive/ { s = $0; sub(/^usage: +/, "", s); sub(/^ +/, "", s); print ".nf"; print esc(s); print ".fi"; next }
    sect == "synopsis" && /^$/ { sect = "desc"; print ".SH DESCRIPTION"; next }
    /^Exit status/ { flush(); sect = "exit"; print ".SH EXIT STATUS"; s = $0; sub(/^Exit status: */, "", s); para = s; next }
    /^Example/ { flush(); sect = "example"; print ".SH EXAMPLE"; print ".nf"; next }
    sect == "example" { if ($0 != "") print esc(substr($0, 3)); next }
    /^  +-/ && !/^                     / {               # an option: "  --opt ARG    what"
        flush(); line = $0; sub(/^ +/, "", line)
        n = match(line, /  +/)
        if (n) { opt = substr(line, 1, n - 1); what = substr(line, n + RLENGTH) }
        else if (split(line, w, " ") > 2) { opt = w[1] " " w[2]; what = substr(line, length(opt) + 2) } # "--opt ARG what" without the gap
        else { opt = line; what = "" }
        if (!inopts) { print ".SH OPTIONS"; inopts = 1 }
        print ".TP"; print "\\fB" esc(opt) "\\fR"; if (what != "") print esc(what); lastopt = 1; next
    }
    /^                    +[^ ]/ && lastopt { s = $0; sub(/^ +/, "", s); print esc(s); next }  # an option continued
    /^  [a-z]/ { flush(); s = $0; sub(/^ +/, "", s); print ".TP"; n = match(s, /  +/); if (n) { print "\\fB" esc(substr(s, 1, n - 1)) "\\fR"; print esc(substr(s, n + RLENGTH)) } else print esc(s); next }
    /:$/ && !/^ / { flush(); print ".SS " esc($0); next }
    /^$/ { flush(); lastopt = 0; next }
    { s = $0; sub(/^ +/, "", s); para = para == "" ? s : para " " s }
    { lastopt = 0 }
    END { flush(); print ".SH SEE ALSO"; if (page != "ecodrive") print "\\fBecodrive\\fR(1); "; print "the documents in the source tree: README.md, docs/formats.md (formats and contracts), docs/physics.md" }
    '
}
summary_of() { "$BIN" --help | awk -v c="$1" '$1 == c { $1 = ""; sub(/^ +/, ""); print; exit }'; }

"$BIN" --help | sed '1s/^usage: //' | {
    echo "usage: ecodrive COMMAND [options]"; echo "       ecodrive --version"; echo
    echo "One program with subcommands, for drivers (the terminal cab), trainers (the score store) and"
    echo "engineers (headless runs, the optimizer, the model workbench). Every command has --help,"
    echo "and a page of its own: ecodrive-COMMAND(1)."
    echo
    echo "Commands:"
    sed -n '/^commands:/,$p' "-" | tail -n +2
    echo
    echo "Exit status: 0 done; 1 bad data (FILE:LINE: message) or the work could not be done; 2 bad arguments; 3 a run that ran but could not be stored (kept pending); 128 + n the cab ended by signal n."
    echo
    echo "Example:"
    echo "  ecodrive run --line demo --driver-model coast"
} | torof ecodrive "an eco-driving trainer for diesel multiple units" > "$OUT/ecodrive.1"

for c in $("$BIN" --list-commands); do
    "$BIN" "$c" --help | torof "ecodrive-$c" "$(summary_of "$c")" > "$OUT/ecodrive-$c.1"
done
echo "man pages: $(ls "$OUT" | wc -l) in $OUT"
