# tests/sh/lib.sh — the start every shell test shares (sourced from the repository root:
# `. tests/sh/lib.sh`): the binary under test in $E ($ECODRIVE, else ./ecodrive), a private scratch
# directory $T removed on exit (also the plan cache, $XDG_CACHE_HOME), a count of cases ($n) and of failures ($fails), and the helpers
# the catalogues use.  A test that stops at its first failure defines its own fail() after this.
E=${ECODRIVE:-./ecodrive}
T=$(mktemp -d "/tmp/ecodrive-$(basename "$0" .sh)-XXXXXX")
trap 'rm -rf "$T"' EXIT
# the reference plan's file cache (scores/plan_cache.h) of this test alone, never $HOME's
export XDG_CACHE_HOME="$T/cache"
# every output's started_utc (docs/formats.md) one fixed time, so that outputs of two commands
# compare byte for byte (tests/outconv.sh unsets it where it checks the clock's)
export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-1798153265}
n=0
fails=0

fail() { echo "FAIL: $*" >&2; fails=$((fails + 1)); }

# expect DESC WANT CMD... : CMD exits 1 and prints exactly WANT on stderr
expect() {
    desc=$1 want=$2
    shift 2
    n=$((n + 1))
    got=$("$@" 2>&1 >/dev/null)
    rc=$?
    if [ "$rc" -ne 1 ] || [ "$got" != "$want" ]; then
        fail "$desc (exit $rc)"
        echo "   want: $want"
        echo "   got:  $got"
    fi
}

# expect_rc RC CMD... : CMD exits RC (its stdout in $T/out, stderr in $T/err); has TEXT: $T/out holds TEXT
expect_rc() { want=$1; shift; "$@" >"$T/out" 2>"$T/err"; rc=$?; [ "$rc" = "$want" ] || fail "exit $rc, expected $want: $*: $(head -c 300 "$T/err")"; }
has() { grep -qF -- "$1" "$T/out" || fail "output of the last command lacks '$1'"; }

# jnum KEY FILE: a number of a one-line JSON object; le / lt A B: A <= B / A < B as numbers
jnum() { sed -n "s/.*\"$1\":\([-0-9.eE+]*\).*/\1/p" "$2"; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 <= b + 0) }'; }
lt() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 < b + 0) }'; }

# fontconfig (under cairo) keeps its caches to the end: not a leak of ours, for LeakSanitizer
lsan_ignore_fontconfig() {
    printf 'leak:libfontconfig.so\n' >"$T/lsan.supp"
    export LSAN_OPTIONS="suppressions=$T/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
}
