# tests/sh/wb.sh — the start the workbench's shell tests share, sourced after tests/sh/lib.sh:
# stop at the first failure; truth logs from $G (`$G --write-log LINE CASE SEED OUT [OPTS]`,
# tests/test_workbench.c) of the train in $S; num FILE EXPR: a Python expression over the JSON
# in FILE (as d).
lsan_ignore_fontconfig
fail() { echo "FAIL: $*" >&2; exit 1; }
G=$(dirname "$E")/tests/test_workbench
S=tests/stock/r1/592
num() { python3 -c "import json,sys; d=json.load(open('$1')); print(eval(sys.argv[1]))" "$2"; }
