#!/bin/sh
# A catalogue of bad scoring-policy files (scores/policy.ini format): each gives
# exactly `FILE:LINE: message` on stderr and exit 1, and nothing is recorded.
set -u
. tests/sh/lib.sh
# bad NAME 'CONTENT (printf format)' 'EXPECTED LINE:MESSAGE'
bad() {
    n=$((n + 1))
    printf "$2" >"$T/$1.ini"
    "$E" run --line demo --driver-model coast --driver "policy test" --db "$T/s.db" --policy "$T/$1.ini" \
        >"$T/out" 2>"$T/err"
    rc=$?
    want="$T/$1.ini:$3"
    [ "$rc" = 1 ] || fail "$1: exit $rc, expected 1"
    [ "$(cat "$T/err")" = "$want" ] || fail "$1: expected '$want', got '$(cat "$T/err")'"
}
bad unknown-key        '[fuel]\nbonus_pr_pct = 2\n'                 "2: unknown key 'bonus_pr_pct' in [fuel]"
bad misspelt-section   '[score]\nbase = 100\n[fule]\nband_pct = 2\n' '4: unknown section [fule]'
bad not-a-number       '[stops]\nper_m = lots\n'                    "2: [stops] per_m is not a number: 'lots'"
bad weight-too-big     '[braking]\nper_event = 5000\n'              '2: [braking] per_event = 5000 is outside 0 … 1000'
bad weight-negative    '[braking]\nper_event = -1\n'                '2: [braking] per_event = -1 is outside 0 … 1000'
bad band-over-100      '[fuel]\nband_pct = 150\n'                   '2: [fuel] band_pct = 150 is outside 0 … 100'
bad duplicate-key      '[fuel]\nband_pct = 2\nband_pct = 3\n'       '3: [fuel] band_pct given twice'
bad empty-value        '[fuel]\npenalty_max =\n'                    "2: [fuel] penalty_max has no value"
bad nan                '[score]\nbase = nan\n'                      "2: [score] base is not a number: 'nan'"
bad overflow           '[score]\nbase = 1e999\n'                    "2: [score] base is not a number: '1e999'"
bad hex-float          '[score]\nbase = 0x10\n'                     "2: [score] base is not a number: '0x10'"
bad unknown-reference  '; the reference = see below\n[fuel]\nreference = nobody\n' \
                       "3: [fuel] reference = 'nobody': expected auto, best-run or coast-driver"
bad long-reference     '[fuel]\nreference = auto-auto-auto-auto\n'  '2: [fuel] reference is longer than 15 characters'
bad no-equals          '[fuel]\nband_pct 2\n'                       '2: syntax error (expected [section] or key = value)'
bad key-before-section 'base = 100\n'                               '1: unknown section []'
bad nul-byte           '[fuel]\nband_pct = 2\000\n'                 '2: NUL byte in text file (binary data?)'
# a missing file: line 0 (the file as a whole)
"$E" run --line demo --driver-model coast --policy "$T/none.ini" >/dev/null 2>"$T/err"
rc=$?
n=$((n + 1))
[ "$rc" = 1 ] && [ "$(cat "$T/err")" = "$T/none.ini: cannot open: No such file or directory" ] \
    || fail "missing policy: exit $rc, '$(cat "$T/err")'"
# a FIFO (it would never end): refused at once
mkfifo "$T/fifo.ini"
timeout 20 "$E" run --line demo --driver-model coast --policy "$T/fifo.ini" >/dev/null 2>"$T/err"
rc=$?
n=$((n + 1))
[ "$rc" = 1 ] && [ "$(cat "$T/err")" = "$T/fifo.ini: not a regular file" ] \
    || fail "FIFO policy: exit $rc, '$(cat "$T/err")'"
# $ECODRIVE_POLICY is read the same way
n=$((n + 1))
ECODRIVE_POLICY="$T/unknown-key.ini" "$E" run --line demo --driver-model coast >/dev/null 2>"$T/err"
[ "$(cat "$T/err")" = "$T/unknown-key.ini:2: unknown key 'bonus_pr_pct' in [fuel]" ] || fail "ECODRIVE_POLICY: '$(cat "$T/err")'"
# nothing was recorded by any of them; the shipped policy still loads
[ -e "$T/s.db" ] && fail "a run was recorded under a bad policy"
"$E" run --line demo --driver-model coast --policy scores/policy.ini >/dev/null || fail "the shipped policy.ini"
[ "$fails" = 0 ] || { echo "policy.sh: $fails failure(s)" >&2; exit 1; }
echo "policy.sh: ok ($n bad policy files)"
