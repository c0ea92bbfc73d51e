#!/bin/sh
# bench/results.sh OUT.md — the output of `make bench` (on stdin) into OUT.md between the
# "make bench: begin/end" markers, with the date, load, cores and the model id (the rest of the
# file, the recorded figures, kept as it was); stdin is echoed to stdout as it comes.
out=${1:-bench/RESULTS.md}
tmp=$(mktemp "${out}.XXXXXX") || exit 1
body=$(mktemp) || exit 1
tee "$body"
{
    sed -n '1,/<!-- make bench: begin -->/p' "$out"
    echo "Run $(date -u '+%Y-%m-%dT%H:%M:%SZ'), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(${ECODRIVE:-build/rel/ecodrive} --version 2>/dev/null | head -1):"
    echo
    echo '```'
    cat "$body"
    echo '```'
    sed -n '/<!-- make bench: end -->/,$p' "$out"
} > "$tmp" && mv "$tmp" "$out"
rm -f "$body"
