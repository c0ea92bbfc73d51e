#!/bin/sh
# Data found from anywhere (issue 15, finding 10; release build: it runs `make install`):
#   1  from a directory outside the repository, the build tree's program finds `--line demo` in
#      its source tree (issue 25); a copy of it with no data beside it does not, and says where
#      it looked and which ids it knows there, with "did you mean";
#   2  with $ECODRIVE_DATA naming the data (lines/, stock/) it is;
#   3  `make install PREFIX=DIR` puts the program in DIR/bin and the data in DIR/share/ecodrive
#      (lines, stock, scores/policy.ini); the installed program started from elsewhere finds
#      the demo line and the 592 by id;
#   3b a second `make install PREFIX=OTHER` rebuilds the PREFIX compiled in (a copy of the
#      installed program outside its bin/ finds OTHER's data); `make uninstall` removes what
#      install put there; DESTDIR puts the files under it (issue 25);
#   4  `ecodrive drive` started from elsewhere in a terminal (tmux) starts on the demo line.
REPO=$PWD
. tests/sh/lib.sh
case "$E" in /*) BIN=$E ;; *) BIN=$REPO/$E ;; esac
mkdir -p "$T/away"
cd "$T/away" || exit 1
run_demo() { "$@" run --line demo --driver-model coast >"$T/out" 2>"$T/err"; }

n=$((n + 1))
env -u ECODRIVE_DATA "$BIN" run --line demo --driver-model coast >"$T/out" 2>"$T/err" \
    || fail "1: the build tree's program from $T/away: $(head -c 300 "$T/err")"
grep -q "fuel" "$T/out" || fail "1: no run summary"
n=$((n + 1))
if [ ! -d /usr/local/share/ecodrive ]; then
    mkdir -p "$T/lone" "$T/data/lines/deme" && : > "$T/data/lines/deme/line.ini"
    cp "$BIN" "$T/lone/ecodrive"
    ECODRIVE_DATA=$T/data "$T/lone/ecodrive" run --line demo --driver-model coast >"$T/out" 2>"$T/err"
    rc=$?
    want="ecodrive: line 'demo' not found: not a directory, nor lines/demo in ., $T/data, /usr/local/share/ecodrive; known lines: deme (did you mean 'deme'?)"
    [ $rc = 2 ] && [ "$(cat "$T/err")" = "$want" ] || fail "1: a lone copy: exit $rc: $(cat "$T/err")"
fi

n=$((n + 1))
ECODRIVE_DATA=$REPO run_demo "$BIN" || fail "2: ECODRIVE_DATA=$REPO: $(head -c 300 "$T/err")"
grep -q "fuel" "$T/out" || fail "2: no run summary"

n=$((n + 1))
make -C "$REPO" --no-print-directory -s install PREFIX="$T/p" >"$T/make.out" 2>&1 || fail "3: make install: $(tail -5 "$T/make.out")"
for f in bin/ecodrive share/ecodrive/lines/demo/line.ini share/ecodrive/stock/592/unit.ini share/ecodrive/scores/policy.ini \
         share/ecodrive/lines/valencia-cuenca; do
    [ -e "$T/p/$f" ] || fail "3: make install did not install $f"
done
env -u ECODRIVE_DATA -u ECODRIVE_POLICY sh -c 'cd /tmp && "$0" run --line demo --stock 592 --driver-model coast' "$T/p/bin/ecodrive" \
    >"$T/out" 2>"$T/err" || fail "3: the installed program from /tmp: $(head -c 300 "$T/err")"
grep -q "fuel" "$T/out" || fail "3: no run summary from the installed program"
# the man pages and the completion (issue 25): one page a command, each saying every option its
# table takes; the completion offers the line ids where --line wants one
n=$((n + 1))
for c in "" $("$T/p/bin/ecodrive" --list-commands | sed 's/^/-/'); do
    [ -s "$T/p/share/man/man1/ecodrive$c.1" ] || fail "3: make install did not install ecodrive$c.1"
done
for o in $("$T/p/bin/ecodrive" run --list-options | sed "s/=$//" | grep -vx -- --help); do
    grep -q -- "$(echo "$o" | sed 's/-/\\\\-/g')" "$T/p/share/man/man1/ecodrive-run.1" || fail "3: ecodrive-run.1 does not say $o"
done
if command -v man >/dev/null; then
    MANWIDTH=80 man -l "$T/p/share/man/man1/ecodrive-run.1" 2>/dev/null | grep -q "^EXIT STATUS" || fail "3: ecodrive-run.1 does not render with an EXIT STATUS"
fi
comp=$(PATH="$T/p/bin:$PATH" bash -c '. "$1"; COMP_WORDS=(ecodrive run --line ""); COMP_CWORD=3; _ecodrive; echo "${COMPREPLY[*]}"' _ "$T/p/share/bash-completion/completions/ecodrive")
case " $comp " in *" demo "*" valencia-cuenca "*) ;; *) fail "3: completing run --line: '$comp'" ;; esac
comp=$(PATH="$T/p/bin:$PATH" bash -c '. "$1"; COMP_WORDS=(ecodrive optimize --dv); COMP_CWORD=2; _ecodrive; echo "${COMPREPLY[*]}"' _ "$T/p/share/bash-completion/completions/ecodrive")
[ "$comp" = "--dv" ] || fail "3: completing optimize --dv: '$comp'"

n=$((n + 1))
make -C "$REPO" --no-print-directory -s install PREFIX="$T/q" >"$T/make.out" 2>&1 || fail "3b: make install: $(tail -5 "$T/make.out")"
mkdir -p "$T/lone2"
cp "$T/q/bin/ecodrive" "$T/lone2/ecodrive"
env -u ECODRIVE_DATA -u ECODRIVE_POLICY sh -c 'cd / && "$0" run --line demo --stock 592 --driver-model coast' "$T/lone2/ecodrive" \
    >"$T/out" 2>"$T/err" || fail "3b: installed for $T/q, moved out of bin/: $(head -c 300 "$T/err")"
make -C "$REPO" --no-print-directory -s uninstall PREFIX="$T/q" >"$T/make.out" 2>&1 || fail "3b: make uninstall: $(tail -5 "$T/make.out")"
[ ! -e "$T/q/bin/ecodrive" ] && [ ! -e "$T/q/share/ecodrive" ] && [ -z "$(find "$T/q" -type f)" ] || fail "3b: make uninstall left $(cd "$T/q" && find . | head -5)"
make -C "$REPO" --no-print-directory -s install PREFIX=/usr DESTDIR="$T/d" >"$T/make.out" 2>&1 || fail "3b: make install DESTDIR: $(tail -5 "$T/make.out")"
[ -x "$T/d/usr/bin/ecodrive" ] && [ -f "$T/d/usr/share/ecodrive/lines/demo/line.ini" ] || fail "3b: DESTDIR: $(cd "$T/d" && find . | head -5)"
"$T/d/usr/bin/ecodrive" --version | grep -q "^data from .*, /usr/share/ecodrive$" || fail "3b: DESTDIR: the program does not look in /usr/share/ecodrive: $("$T/d/usr/bin/ecodrive" --version)"
make -C "$REPO" --no-print-directory -s install PREFIX="$T/p" >"$T/make.out" 2>&1 || fail "3b: make install again: $(tail -5 "$T/make.out")"

n=$((n + 1))
if command -v tmux >/dev/null; then
    TM="tmux -L ecodrive-datadir-$$"
    $TM new-session -d -s cab -x 100 -y 30 -c /tmp \
        "env -u ECODRIVE_DATA XDG_DATA_HOME=$T/data LANG=C.UTF-8 $T/p/bin/ecodrive drive --db $T/s.db --driver t; echo EXITED \$?; sleep 30"
    i=0
    until $TM capture-pane -p -t cab | grep -q "ready at Villanueva de Prácticas" || [ $i -ge 100 ]; do sleep 0.1; i=$((i + 1)); done
    $TM capture-pane -p -t cab | grep -q "ready at Villanueva de Prácticas" \
        || fail "4: drive from /tmp did not start on the demo line: $($TM capture-pane -p -t cab | head -5)"
    $TM send-keys -t cab q y
    # the cab gone before its server: killed while it was still storing its run, it went on
    # writing $T/s.db's -wal and -shm after the EXIT trap had removed $T, and left the directory
    i=0
    until $TM capture-pane -p -t cab | grep -q "EXITED" || [ $i -ge 100 ]; do sleep 0.1; i=$((i + 1)); done
    $TM kill-server 2>/dev/null
fi
[ "$fails" = 0 ] && echo "datadir_rel: ok ($n cases)"
[ "$fails" = 0 ]
