#!/bin/sh
# The loaders' catalogue of bad inputs: each case writes one malformed file into a copy
# of a good line or stock and checks the exact `FILE:LINE: message` and exit 1.
# Also: CRLF and a UTF-8 BOM are accepted; the run --json keys; bad arguments exit 2.
. tests/sh/lib.sh

newline() { rm -rf "$T/l"; cp -r lines/test-stop "$T/l"; }
newstock() { rm -rf "$T/s"; cp -r stock/592 "$T/s"; }
runl() { "$E" run --line "$T/l" --stock stock/592 --driver-model flatout; }
runs() { "$E" run --line lines/test-stop --stock "$T/s" --driver-model flatout; }
runsc() { "$E" run --line lines/test-stop --stock stock/592 --script "$T/script.csv"; }
put() { printf "$2" > "$T/$1"; }

# ---- line: profile.csv
newline; put l/profile.csv 'km,alt\n0,0\n10,0\n'
expect "profile: missing column" "$T/l/profile.csv:1: missing column 'altitude_m' in the header" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n5,abc\n10,0\n'
expect "profile: non-numeric cell" "$T/l/profile.csv:3: column 'altitude_m' is not a number: 'abc'" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n5,0\n4,0\n10,0\n'
expect "profile: km not increasing" "$T/l/profile.csv:4: km 4 is not after the previous row's km 5" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n5,0\n'
expect "profile: short of length_km" "$T/l/profile.csv:3: the profile must run from km 0 to length_km 10 (last km is 5)" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n1,200\n10,0\n'
expect "profile: too steep" "$T/l/profile.csv:3: gradient 200.0 ‰ from km 0 to 1 is steeper than 100 ‰" runl
newline; put l/profile.csv 'km,altitude_m\n1,0\n10,0\n'
expect "profile: first km not 0" "$T/l/profile.csv:2: the first profile point must be at km 0, not 1" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n5,1e999\n10,0\n'
expect "profile: overflowing number" "$T/l/profile.csv:3: column 'altitude_m' is not a number: '1e999'" runl
newline; put l/profile.csv 'km,altitude_m\n0,0\n5\n10,0\n'
expect "profile: missing field" "$T/l/profile.csv:3: expected 2 fields as in the header, found 1" runl
newline; put l/profile.csv ''
expect "profile: empty file" "$T/l/profile.csv:1: empty file: no header row" runl
newline; { printf 'km,altitude_m\n0,0\n# '; head -c 5000 /dev/zero | tr '\0' x; printf '\n10,0\n'; } > "$T/l/profile.csv"
expect "profile: a huge line" "$T/l/profile.csv:3: line longer than 4096 bytes" runl
newline; printf 'km,altitude_m\n0,0\n5,\000\n10,0\n' > "$T/l/profile.csv"
expect "profile: NUL byte" "$T/l/profile.csv:3: NUL byte in text file (binary data?)" runl
# ---- line: curves, tunnels, speed
newline; put l/curves.csv 'from_km,to_km,radius_m\n1,2,-300\n'
expect "curves: negative radius" "$T/l/curves.csv:2: radius -300 m must be positive" runl
newline; put l/curves.csv 'from_km,to_km,radius_m\n1,3,500\n2,4,600\n'
expect "curves: overlapping" "$T/l/curves.csv:3: curve from km 2 overlaps the previous curve (to km 3); sort them" runl
newline; put l/curves.csv 'from_km,to_km,radius_m\n3,2,500\n'
expect "curves: ends before it starts" "$T/l/curves.csv:2: curve ends (km 2) before it starts (km 3)" runl
newline; put l/tunnels.csv 'from_km,to_km,name\n9,12,Long\n'
expect "tunnels: beyond the line" "$T/l/tunnels.csv:2: km 12 is outside the line (0 … 10 km)" runl
newline; put l/tunnels.csv 'from_km,to_km,name\n1,2,"Open\n'
expect "tunnels: unterminated quote" "$T/l/tunnels.csv:2: unterminated quoted field" runl
newline; put l/speed.csv 'km,limit_kmh\n0.5,120\n'
expect "speed: first row not at km 0" "$T/l/speed.csv:2: the first limit must be at km 0, not 0.5" runl
newline; put l/speed.csv 'km,limit_kmh\n0,0\n'
expect "speed: zero limit" "$T/l/speed.csv:2: limit 0 km/h must be above 0 and at most 500 km/h" runl
newline; put l/heading.csv 'km,heading_deg\n0,400\n'
expect "heading: out of range" "$T/l/heading.csv:2: heading 400° is outside 0 … 360°" runl
# ---- line: kmposts.csv (optional; a change of kilometre-post series, issue 26: no negative posts)
newline; put l/kmposts.csv 'km,pk,pk_direction\n5,100,2\n'
expect "kmposts: direction" "$T/l/kmposts.csv:2: pk_direction must be 1 or -1, not 2" runl
newline; put l/kmposts.csv 'km,pk,pk_direction\n5,100,1\n4,90,1\n'
expect "kmposts: km not increasing" "$T/l/kmposts.csv:3: km 4 is not after the previous row's km 5" runl
newline; put l/kmposts.csv 'km,pk,pk_direction\n50,100,1\n'
expect "kmposts: off the line" "$T/l/kmposts.csv:2: km 50 is outside the line (0 … 10 km)" runl
# the posts as kmposts.csv says (pk_origin 0 rising, then 100 falling from km 5)
n=$((n + 1))
newline; put l/kmposts.csv 'km,pk,pk_direction\n5,100,-1\n'
"$E" run --line "$T/l" --stock stock/592 --driver-model flatout --trace "$T/pk.csv" >/dev/null 2>&1
[ "$(awk -F, '$1 == "4.9000" || $1 == "5.0000" || $1 == "6.0000" { printf "%s ", $2 }' "$T/pk.csv")" = "4.9000 100.0000 99.0000 " ] \
    || fail "kmposts: posts $(awk -F, '$1 == "4.9000" || $1 == "5.0000" || $1 == "6.0000" { printf "%s ", $2 }' "$T/pk.csv")"
# ---- line: stations.csv
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:61:00,08:07:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: bad time" "$T/l/stations.csv:3: arrive time '08:61:00' is not hh:mm or hh:mm:ss (two-digit minutes and seconds)" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:06:00,08:07:00,maybe\n10,C,08:13:00,,yes\n'
expect "stations: stop not yes/no" "$T/l/stations.csv:3: stop must be 'yes' or 'no', not 'maybe'" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:06:00,08:07:00,yes\n10,C,08:05:00,,yes\n'
expect "stations: time backwards" "$T/l/stations.csv:4: time goes backwards: 08:05:00 is before the previous station's time" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:06:00,,yes\n'
expect "stations: no terminus" "$T/l/stations.csv:3: the last station must be the terminus: at length_km 10, stop = yes, an arrival and no departure" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:06:00,08:07:00\n10,C,08:13:00,,yes\n'
expect "stations: missing field" "$T/l/stations.csv:3: expected 5 fields as in the header, found 4" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,08:06:00,08:07:00,yes\n5,B2,08:08:00,08:09:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: km repeated" "$T/l/stations.csv:4: km 5 is not after the previous station's km 5" runl
# ---- line: line.ini
newline; printf '[line]\nname = x\npk_origin = 0\npk_direction = 1\n' > "$T/l/line.ini"
expect "line.ini: missing key" "$T/l/line.ini:4: missing key 'length_km' in [line]" runl
newline; printf '[line]\nname = x\nlenght_km = 10\n' > "$T/l/line.ini"
expect "line.ini: misspelt key" "$T/l/line.ini:3: unknown key 'lenght_km' in [line]" runl
newline; printf '[line]\nname = x\nlength_km = ten\n' > "$T/l/line.ini"
expect "line.ini: not a number" "$T/l/line.ini:3: [line] length_km is not a number: 'ten'" runl
newline; printf '[line]\nname = x\nlength_km = 10\npk_origin = 0\npk_direction = 2\n' > "$T/l/line.ini"
expect "line.ini: pk_direction out of range" "$T/l/line.ini:5: [line] pk_direction = 2 is outside -1 … 1" runl
newline; printf '[line]\nname = x\nthis is not ini\n' > "$T/l/line.ini"
expect "line.ini: not key = value" "$T/l/line.ini:3: syntax error (expected [section] or key = value)" runl
# ---- stock
newstock; put s/traction.csv 'speed_kmh,n1,n2,n3,n4,n5,n6\n0,10,20,30,40,50,60\n50,10,20,15,40,50,60\n'
expect "traction: notch gives less than the one below" "$T/s/traction.csv:3: notch 3 gives less effort (15 kN) than notch 2 (20 kN)" runs
newstock; put s/traction.csv 'speed_kmh,n1,n2,n3,n4,n5,n6\n10,10,20,30,40,50,60\n'
expect "traction: first row not at 0" "$T/s/traction.csv:2: the first row must be at speed_kmh 0, not 10" runs
newstock; sed -i 's/^1,6,/1,7,/' "$T/s/fuel.csv"
expect "fuel: notch out of range" "$T/s/fuel.csv:$(grep -n '^1,7,' "$T/s/fuel.csv" | cut -d: -f1): notch must be a whole number 0 … 6, not 7" runs
newstock; grep -v '^2,3,' stock/592/fuel.csv > "$T/s/fuel.csv"
expect "fuel: a gear/notch row missing" "$T/s/fuel.csv:$(grep -c '' "$T/s/fuel.csv"): no row for gear 2 notch 3" runs
newstock; printf '\n[effects]\ncurve = bogus\n' >> "$T/s/unit.ini"
expect "unit.ini: unknown curve formula" "$T/s/unit.ini:$(grep -c '' "$T/s/unit.ini"): [effects] curve: formula 'bogus' is not one of r8 hay k600 k700 k800 desdouits rockl r400" runs
newstock; sed -i 's/^mass_t = 135/mass_t = -135/' "$T/s/unit.ini"
expect "unit.ini: negative mass" "$T/s/unit.ini:$(grep -n '^mass_t' "$T/s/unit.ini" | cut -d: -f1): [unit] mass_t = -135 is outside 1 … 100000" runs
# ---- driving scripts
put script.csv 'km,notch\n0,6\n5,7\n'
expect "script: notch out of range" "$T/script.csv:3: notch 7 is out of range: 0 … 6 traction, 0 … -4 brake" runsc
put script.csv 'km,notch\n0,6\n5,0\n4,-2\n'
expect "script: km going back" "$T/script.csv:4: km 4 is before the previous row's km 5 (rows go in running order)" runsc
put script.csv 'km,notch\n0,2.5\n'
expect "script: fractional traction notch" "$T/script.csv:2: traction notch 2.5 must be a whole number (brake positions may be decimal)" runsc
put script.csv '# line = valencia-cuenca\nkm,notch\n0,6\n'
expect "script: recorded for another line" "$T/script.csv:1: recorded for line 'valencia-cuenca', not 'test-stop' as given" runsc
put script.csv 'km,notch\n'
expect "script: no rows" "$T/script.csv:1: no rows: a script needs at least one km,notch row" runsc
put script.csv 'km,notch\n0,-4.5\n'
expect "script: brake beyond -4" "$T/script.csv:2: notch -4.5 is out of range: 0 … 6 traction, 0 … -4 brake" runsc

# ---- not a regular file: refused at once, never read to an end that does not come (issue 18 §1)
runlt() { timeout 20 "$E" run --line "$T/l" --stock stock/592 --driver-model flatout; }
newline; rm "$T/l/profile.csv"; mkfifo "$T/l/profile.csv"
expect "profile: a FIFO" "$T/l/profile.csv: not a regular file" runlt
newline; ln -s /dev/zero "$T/l/curves.csv"
expect "curves (optional): a link to /dev/zero" "$T/l/curves.csv: not a regular file" runlt
newline; mkfifo "$T/l/tunnels.csv"
expect "tunnels (optional): a FIFO" "$T/l/tunnels.csv: not a regular file" runlt
newline; ln -sf /dev/urandom "$T/l/line.ini"
expect "line.ini: a link to /dev/urandom" "$T/l/line.ini: not a regular file" runlt
newstock; rm "$T/s/unit.ini"; mkfifo "$T/s/unit.ini"
expect "unit.ini: a FIFO" "$T/s/unit.ini: not a regular file" timeout 20 "$E" run --line lines/test-stop --stock "$T/s" --driver-model flatout
rm -f "$T/script.csv"; mkfifo "$T/script.csv"
expect "script: a FIFO" "$T/script.csv: not a regular file" timeout 20 "$E" run --line lines/test-stop --stock stock/592 --script "$T/script.csv"
rm -f "$T/script.csv"
# ---- an optional file that is there but cannot be read is an error, not skipped (issue 18 §2)
newline; ln -s "$T/l/no-such-file" "$T/l/heading.csv"
expect "heading (optional): a dangling link" "$T/l/heading.csv: cannot open: No such file or directory" runl
# unreadable (chmod 000): root reads it anyway, so this case runs as nobody when it can.  The
# program and the stock are copied into $T first: a clone in a private directory (root's home,
# a mktemp -d: 0700) is out of nobody's reach (issue 25); under valgrind $E is a wrapper script,
# whose binary and suppressions are copied too
as_nobody() { setpriv --reuid=nobody --regid=nogroup --clear-groups env XDG_CACHE_HOME=/nonexistent "$@"; }
if [ "$(id -u)" = 0 ] && command -v setpriv >/dev/null && id nobody >/dev/null 2>&1; then
    newline; newstock; chmod 755 "$T"; mkdir -p "$T/bin"
    if [ "$(head -c 2 "$E")" = "#!" ]; then
        cp "$(sed -n 's/^BIN=//p' "$E")" "$T/bin/ecodrive.real"; cp "$(sed -n 's/^SUPP=//p' "$E")" "$T/bin/valgrind.supp"
        sed "s#^BIN=.*#BIN=$T/bin/ecodrive.real#; s#^SUPP=.*#SUPP=$T/bin/valgrind.supp#" "$E" > "$T/bin/ecodrive"
    else
        cp "$E" "$T/bin/ecodrive"
    fi
    chmod -R a+rX "$T/l" "$T/s" "$T/bin"; chmod 755 "$T/bin/ecodrive"
    chmod 000 "$T/l/heading.csv" 2>/dev/null || { printf 'km,heading_deg\n0,90\n' > "$T/l/heading.csv"; chmod 000 "$T/l/heading.csv"; }
    if as_nobody sh -c 'cd / && "$0" --help' "$T/bin/ecodrive" >/dev/null 2>&1; then
        expect "heading (optional): unreadable (as nobody)" "$T/l/heading.csv: cannot open: Permission denied" \
            as_nobody sh -c 'cd / && "$0" run --line "$1" --stock "$2" --driver-model flatout' "$T/bin/ecodrive" "$T/l" "$T/s"
    else
        echo "cli.sh: skipped 'unreadable (as nobody)': nobody cannot run a copy of $E in $T" >&2
    fi
fi

# ---- names: well-formed UTF-8 without control characters (issue 18 §3)
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,D\303,08:06:00,08:07:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: name not UTF-8" "$T/l/stations.csv:3: station name: byte 0xc3 at character 2 is not well-formed UTF-8" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A\tB,,08:00:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: a tab in a name" "$T/l/stations.csv:2: station name: control character U+0009 at character 2" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,\300\201,,08:00:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: an overlong form" "$T/l/stations.csv:2: station name: byte 0xc0 at character 1 is not well-formed UTF-8" runl
newline; printf '[line]\nname = Test \033[31mred\nlength_km = 10\npk_origin = 0\npk_direction = 1\n' > "$T/l/line.ini"
expect "line.ini: ESC in the name" "$T/l/line.ini:2: [line] name: control character U+001B at character 6" runl
newstock; sed -i 's/^name = .*/name = 592\xc2\x85x/' "$T/s/unit.ini"
expect "unit.ini: a C1 control in the name" "$T/s/unit.ini:$(grep -n '^name' "$T/s/unit.ini" | cut -d: -f1): [unit] name: control character U+0085 at character 4" runs
newline; mv "$T/l" "$(printf '%s/l\tx' "$T")"
expect "line directory named with a tab" "$(printf '%s/l\tx' "$T"): the directory's name is the line's id: control character U+0009 at character 2" \
    "$E" run --line "$(printf '%s/l\tx' "$T")" --stock stock/592 --driver-model flatout
rm -rf "$(printf '%s/l\tx' "$T")"
newstock; mv "$T/s" "$(printf '%s/s\033' "$T")"
expect "stock directory named with ESC" "$(printf '%s/s\033' "$T"): the directory's name is the stock's id: control character U+001B at character 2" \
    "$E" run --line lines/test-stop --stock "$(printf '%s/s\033' "$T")" --driver-model flatout
rm -rf "$(printf '%s/s\033' "$T")"

# ---- INI rules between keys: the key's own line, not 0 (issue 18 §4)
newline; printf '[line]\nname = x\nlength_km = 10\npk_direction = 0\npk_origin = 0\n' > "$T/l/line.ini"
expect "line.ini: pk_direction 0" "$T/l/line.ini:4: [line] pk_direction must be 1 or -1, not 0" runl
newstock; sed -i 's/^engines = .*/engines = 2.5/' "$T/s/unit.ini"
expect "unit.ini: engines not whole" "$T/s/unit.ini:$(grep -n '^engines' "$T/s/unit.ini" | cut -d: -f1): [unit] engines must be a whole number, not 2.5" runs
newstock; sed -i 's/^mass_t = .*/mass_t = 1/' "$T/s/unit.ini"
expect "unit.ini: tare above mass" "$T/s/unit.ini:$(grep -n '^tare_t' "$T/s/unit.ini" | cut -d: -f1): [unit] tare_t $(sed -n 's/^tare_t = //p' "$T/s/unit.ini") is above mass_t 1" runs

# ---- the origin and terminus are stops, a stop is 150 m from its neighbours (issue 18 §6)
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,no\n5,B,08:06:00,08:07:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: origin not a stop" "$T/l/stations.csv:2: the origin must be a stop (stop = yes): the train starts there" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n0.1,B,08:01:00,08:02:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: a stop 100 m from the origin" "$T/l/stations.csv:3: station at km 0.1 is 100 m after the one at km 0: a stop and its neighbours must be at least 150 m apart (the stop tolerance)" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n9.95,B,08:10:00,08:11:00,yes\n10,C,08:13:00,,yes\n'
expect "stations: a stop 50 m before the terminus" "$T/l/stations.csv:4: station at km 10 is 50 m after the one at km 9.95: a stop and its neighbours must be at least 150 m apart (the stop tolerance)" runl
newline; put l/stations.csv 'km,name,arrive,depart,stop\n0,A,,08:00:00,yes\n5,B,,08:06:00,no\n10,C,08:13:00,,yes\n'
n=$((n + 1)); out=$("$E" optimize --line "$T/l" --stock stock/592 --from B 2>&1 >/dev/null); rc=$?
[ $rc -eq 2 ] && [ "$out" = "ecodrive optimize: --from 'B' is a timing point (stop = no), not a stop" ] || fail "optimize --from a timing point: exit $rc: $out"

# ---- polish (issue 18 §8): each message says what the rule is and the value as written.
# polish FILE WANT DESC CMD CONTENT: FILE (in fresh copies of the line and stock) holds CONTENT
# (printf format), CMD exits 1 saying "FILE:WANT"
polish() { newline; newstock; f=$1 w=$2 d=$3 c=$4; shift 4; printf "$@" >"$T/$f"; expect "$d" "$T/$f:$w" $c; }
polish l/profile.csv "1: no data rows: the profile needs points from km 0 to length_km 10" "profile: header only" runl 'km,altitude_m\n'
polish l/stations.csv "2: depart time '8:0' is not hh:mm or hh:mm:ss (two-digit minutes and seconds)" "stations: one-digit minutes" \
    runl 'km,name,arrive,depart,stop\n0,A,,8:0,yes\n5,B,08:06:00,08:07:00,yes\n10,C,08:13:00,,yes\n'
polish l/line.ini "1: unclosed section header (expected [name])" "line.ini: unclosed section header" \
    runl '[line\nname = x\nlength_km = 10\npk_origin = 0\npk_direction = 1\n'
polish script.csv "3: notch -4.0000001 is out of range: 0 … 6 traction, 0 … -4 brake" "script: brake a hair beyond -4" runsc 'km,notch\n0,6\n5,-4.0000001\n'
polish s/traction.csv "3: the table stops at speed_kmh 5: it must reach the unit's max_speed_kmh 140" "traction: short of max_speed_kmh" \
    runs 'speed_kmh,n1,n2,n3,n4,n5,n6\n0,10,20,30,40,50,60\n5,10,20,30,40,50,60\n'
# found by the fuzzer (10-minute pass after issue 18): second gear from under 3 km/h never shifts down, at rest
# its effort F·gear2/v was infinite and the run crashed (SIGSEGV)
polish s/unit.ini "$(grep -n '^gear2' stock/592/unit.ini | cut -d: -f1): [transmission] gear2_from_kmh 0.9 must be 0 (second gear throughout) or above 3 km/h (the down-shift hysteresis): else a train at rest stays in second gear" \
    "unit.ini: gear2_from_kmh inside the hysteresis" runs "$(sed 's/^gear2_from_kmh = .*/gear2_from_kmh = 0.9/' stock/592/unit.ini)\n"
# a '#line=x' comment without spaces names the line as '# line = x' does (scripts and logs always read it so)
polish script.csv "1: recorded for line 'valencia-cuenca', not 'test-stop' as given" "script: #line= without spaces" runsc '#line=valencia-cuenca\nkm,notch\n0,6\n'
# plot --trace: the trace is checked against the line (a `# line =` comment, its km, pk, altitude, stations)
plott() { "$E" plot --line lines/test-flat --stock stock/592 --trace "$T/tr.csv" --out "$T/tr.png"; }
H='km,pk,station,notch,speed_kmh,max_kmh,time_s,altitude_m,fuel_lph_engine,fuel_l' R0='0,0,Start,6,0,140,0,0,10,0'
polish tr.csv "1: recorded for line 'test-stop', not 'test-flat' as given" "plot --trace: #line= another line" plott "#line=test-stop\n$H\n$R0\n"
polish tr.csv "3: station 'Middle' at km 5 is not a station of line 'test-flat' there: a trace from another line?" \
    "plot --trace: a station the line lacks" plott "$H\n$R0\n5,5,Middle,-2,0,140,300,0,10,3\n"
polish tr.csv "2: altitude_m 200 at km 0 is not line 'test-flat''s 0.00 m there: a trace from another line?" \
    "plot --trace: another profile" plott "$H\n0,0,Start,6,0,140,0,200,10,0\n"
polish tr.csv "3: km 19 is off line 'test-flat' (0 … 10 km): a trace from another line?" "plot --trace: beyond the line" plott \
    "$H\n$R0\n19,19,,6,100,140,600,0,10,3\n"
n=$((n + 1)); out=$("$E" import ttobench /dev/null --out "$T/imp" --depart 8:0 2>&1); rc=$?
[ $rc -eq 2 ] && [ "$out" = "ecodrive import: --depart 8:0: expected a time of day hh:mm or hh:mm:ss" ] \
    || fail "import --depart 8: exit $rc: $out"

# ---- accepted: CRLF line ends and a UTF-8 byte-order mark
newline; printf '\357\273\277km,altitude_m\r\n0,0\r\n10,0\r\n' > "$T/l/profile.csv"
n=$((n + 1)); runl >/dev/null 2>"$T/err" || fail "CRLF + BOM profile refused: $(cat "$T/err")"

# ---- nothing written on bad input: the trace is not created
newline; put l/speed.csv 'km,limit_kmh\n0,0\n'
"$E" run --line "$T/l" --stock stock/592 --driver-model flatout --trace "$T/trace.csv" >/dev/null 2>&1
n=$((n + 1)); [ ! -e "$T/trace.csv" ] || fail "a trace was written for a run that could not load"

# ---- bad arguments exit 2 with one line
n=$((n + 1)); out=$("$E" run --line lines/demo --driver-model nobody 2>&1); rc=$?
[ $rc -eq 2 ] && [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "bad driver model: exit $rc: $out"
n=$((n + 1)); "$E" run --dx -1 --driver-model flatout >/dev/null 2>&1; [ $? -eq 2 ] || fail "--dx -1 should exit 2"
n=$((n + 1)); out=$("$E" frobnicate 2>&1); rc=$?
[ $rc -eq 2 ] && [ "$out" = "ecodrive: unknown command 'frobnicate' (ecodrive --help lists them)" ] || fail "unknown command: exit $rc: $out"
# a step too small for the train: exit 2, naming --dx (issue 18 §5)
n=$((n + 1)); out=$("$E" run --line lines/test-stop --stock stock/592 --dx 1e-9 --driver-model flatout 2>&1); rc=$?
[ $rc -eq 2 ] && [ "$out" = "ecodrive: --dx 1e-09: a step this small gives 70200000 mass points along the 70.2 m train (at most 10000; give --nx or a longer step)" ] \
    || fail "--dx 1e-9: exit $rc: $out"
n=$((n + 1)); "$E" run --help | grep -q 'usage: ecodrive run' || fail "run --help"
# ---- one help layout, one answer to one mistake (issue 25)
for c in run batch frontier optimize drive plot compare diagnose calibrate fit "import ttobench" "export ttobench"; do
    n=$((n + 1)); h=$("$E" $c --help); rc=$?
    [ $rc = 0 ] || fail "$c --help: exit $rc"
    echo "$h" | head -1 | grep -q "^usage: ecodrive $c" || fail "$c --help: no usage line first"
    echo "$h" | grep -q "^Exit status: " || fail "$c --help: no exit status"
    echo "$h" | grep -q "^Example" || fail "$c --help: no example"
    echo "$h" | head -1 | grep -q -- " --line L --stock S" && fail "$c --help: the defaulted --line and --stock shown as required"
    echo "$h" | grep -q "%%" && fail "$c --help: a literal %%"
done
n=$((n + 1)); out=$("$E" run --driver-model coast --dx 2>&1); rc=$?
[ $rc = 2 ] && [ "$out" = "ecodrive run: --dx needs a value (see --help)" ] || fail "--dx without a value: exit $rc: $out"
n=$((n + 1)); out=$("$E" optimize --line 2>&1); rc=$?
[ $rc = 2 ] && [ "$out" = "ecodrive optimize: --line needs a value (see --help)" ] || fail "--line without a value: exit $rc: $out"
n=$((n + 1)); out=$("$E" run --scrpt x.csv 2>&1); rc=$?
[ $rc = 2 ] && [ "$out" = "ecodrive run: bad option '--scrpt' (did you mean --script? see --help)" ] || fail "a mistyped option: exit $rc: $out"
n=$((n + 1)); out=$("$E" runn 2>&1); rc=$?
[ $rc = 2 ] && [ "$out" = "ecodrive: unknown command 'runn' (did you mean 'run'? ecodrive --help lists them)" ] || fail "a mistyped command: exit $rc: $out"
n=$((n + 1)); out=$("$E" run --line deom --driver-model coast 2>&1); rc=$?
[ $rc = 2 ] && case "$out" in "ecodrive: line 'deom' not found: not a directory, nor lines/deom in ., "*"; known lines: "*" demo "*" (did you mean 'demo'?)") true ;; *) false ;; esac \
    || fail "a mistyped line id: exit $rc: $out"
# a directory that is no line is the same mistake as an id that is none: exit 2, not 1 with FILE:0:
n=$((n + 1)); mkdir -p "$T/notaline"; out=$("$E" run --line "$T/notaline" --driver-model coast 2>&1); rc=$?
[ $rc = 2 ] && case "$out" in "ecodrive: line '$T/notaline' not found: a directory without line.ini; known lines: "*) true ;; *) false ;; esac \
    || fail "a directory that is no line: exit $rc: $out"
n=$((n + 1)); out=$("$E" run --stock "$T/notaline" --driver-model coast 2>&1); rc=$?
[ $rc = 2 ] && [ "$out" = "ecodrive: stock '$T/notaline' not found: a directory without unit.ini; known stock: 592" ] || fail "a directory that is no stock: exit $rc: $out"
n=$((n + 1)); out=$("$E" --version); rc=$?
[ $rc = 0 ] && echo "$out" | head -1 | grep -q "^ecodrive [0-9]" && echo "$out" | grep -q "^model id   [0-9a-f]\{16\} " || fail "--version: exit $rc: $out"
n=$((n + 1)); "$E" run --list-options | grep -qx -- "--dx=" && "$E" run --list-options | grep -qx -- "--json" || fail "run --list-options"
# import and export list and take only the common options they read (import: no --line; export: --line, --stock)
n=$((n + 1)); "$E" export ttobench --help | grep -q -- "--dx\|--effect\|--nx" && fail "export --help lists options it ignores"
n=$((n + 1)); "$E" import --help | grep -q -- "^  --line" && fail "import --help lists --line, which it ignores"
n=$((n + 1)); "$E" export ttobench --line demo --dx 0.2 --out "$T/x.json" 2>/dev/null; [ $? = 2 ] || fail "export --dx: not refused"

# ---- with --json an error is also a JSON object on stdout (issue 18 §5)
newline; put l/speed.csv 'km,limit_kmh\n0,0\n'
n=$((n + 1)); out=$("$E" run --line "$T/l" --stock stock/592 --driver-model flatout --json 2>/dev/null); rc=$?
[ $rc -eq 1 ] && [ "$out" = '{"error":"'"$T"'/l/speed.csv:2: limit 0 km/h must be above 0 and at most 500 km/h"}' ] || fail "run --json error: exit $rc: $out"
n=$((n + 1)); out=$("$E" compare "$T/nolog.csv" --line lines/test-stop --stock stock/592 --json 2>/dev/null); rc=$?
[ $rc -eq 1 ] && [ "$out" = '{"error":"'"$T"'/nolog.csv: cannot open: No such file or directory"}' ] || fail "compare --json error: exit $rc: $out"
n=$((n + 1)); out=$("$E" optimize --line "$T/l" --stock stock/592 --json 2>/dev/null); rc=$?
[ $rc -eq 1 ] && [ "$out" = '{"error":"'"$T"'/l/speed.csv:2: limit 0 km/h must be above 0 and at most 500 km/h"}' ] || fail "optimize --json error: exit $rc: $out"
n=$((n + 1)); out=$("$E" run --line lines/nonesuch --driver-model flatout --json 2>/dev/null); rc=$?
[ $rc -eq 2 ] && [ "$out" = '{"error":"line '"'lines/nonesuch'"' not found: no such directory; known lines: '"$(ls lines | tr '\n' ' ' | sed 's/ $//')"'"}' ] || fail "run --json bad line: exit $rc: $out"

# ---- run --json: the docs/formats.md keys (demo: its tunnels, curves and timetable; the keys are
# every line's, and Valencia–Cuenca took 10 s under valgrind)
n=$((n + 1))
json=$("$E" run --line lines/demo --stock stock/592 --driver-model coast --json)
for k in time_s fuel_l fuel_l_per_km co2_kg cost score delay_s overspeed_events decel_events late_events; do
    printf '%s' "$json" | grep -q "\"$k\":" || fail "run --json lacks key $k"
done
# ---- the trace has the docs/formats.md columns
n=$((n + 1))
"$E" run --line lines/demo --stock stock/592 --driver-model flatout --trace "$T/t.csv" >/dev/null || fail "trace run"
grep -v "^#" "$T/t.csv" | head -1 | grep -qx 'km,pk,station,notch,speed_kmh,limit_kmh,max_kmh,time_s,clock,scheduled,diff_min,altitude_m,gradient_permille,wind_kmh,wind_from_deg,effort_kN,resistance_kN,accel_ms2,dt_s,rpm,fuel_lph_engine,fuel_l,gear,advice,limit_change_kmh,stop_min' || fail "trace header"

echo "cli.sh: $n checks, $fails failed"
[ "$fails" -eq 0 ]
