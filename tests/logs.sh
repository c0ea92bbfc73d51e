#!/bin/sh
# The catalogue of bad measured logs (docs/formats.md `time_s,km,speed_kmh,notch[,fuel_l]`): each
# case writes one malformed log and checks the exact `FILE:LINE: message` of
# `ecodrive compare LOG --line tests/lines/wb-line --stock 592` and exit 1.  Then the
# defects a recorder really has — repeated timestamps, a GPS jump, a gap, a GPS that
# stays off for a while, a 10 Hz log — are reported on stderr and handled (exit 0).
. tests/sh/lib.sh

put() { printf "$1" > "$T/log.csv"; }
cmp() { "$E" compare "$T/log.csv" --line tests/lines/wb-line --stock tests/stock/r1/592; }
F="$T/log.csv"
H='time_s,km,speed_kmh,notch,fuel_l\n'

# ---- the columns and cells
put 'time_s,km,speed_kmh\n0,0,0\n1,0.001,5\n'
expect "missing column" "$F:1: missing column 'notch' in the header" cmp
put '# line = wb-line\ntime_s,km,notch,speed_kmh,km\n0,0,0,0,0\n'
expect "column twice" "$F:2: column 'km' appears twice in the header" cmp
put "$H"'0,0,0,6,0\n1,0.001,fast,6,0.1\n'
expect "non-numeric cell" "$F:3: column 'speed_kmh' is not a number: 'fast'" cmp
put "$H"'0,0,0,6,0\n1,,3,6,0.1\n'
expect "empty cell" "$F:3: column 'km' is empty" cmp
put "$H"'0,0,0,6,0\n1,0.001,3,6,1e999\n'
expect "overflowing number" "$F:3: column 'fuel_l' is not a number: '1e999'" cmp
put "$H"'0,0,0,6,0\n1,0.001,3,6\n'
expect "missing field" "$F:3: expected 5 fields as in the header, found 4" cmp
put "$H"'0,0,0,6,0\n1,0.001,"3,6,0.1\n'
expect "unterminated quote" "$F:3: unterminated quoted field" cmp
printf 'time_s,km,speed_kmh,notch\n0,0,0,6\n1,0.001,\0003,6\n' > "$F"
expect "NUL byte" "$F:3: NUL byte in text file (binary data?)" cmp
rm -f "$F"; mkfifo "$F"
expect "a FIFO (never ends)" "$F: not a regular file" timeout 20 "$E" compare "$F" --line tests/lines/wb-line --stock tests/stock/r1/592
rm -f "$F"; ln -s /dev/zero "$F"
expect "a link to /dev/zero" "$F: not a regular file" timeout 20 "$E" compare "$F" --line tests/lines/wb-line --stock tests/stock/r1/592
rm -f "$F"
{ printf "$H"'0,0,0,6,0\n# '; head -c 5000 /dev/zero | tr '\0' x; printf '\n1,0.001,3,6,0.1\n'; } > "$F"
expect "a line longer than 4096 bytes" "$F:3: line longer than 4096 bytes" cmp
put ''
expect "empty file" "$F:1: empty file: no header row" cmp
put '# line = wb-line\n\n'
expect "only comments" "$F:2: empty file: no header row" cmp
# ---- the values
put "$H"'0,0,0,6,0\n10,0.05,30,6,0.1\n5,0.02,20,6,0.2\n'
expect "time going back" "$F:4: time_s 5 is before the previous sample's 10 (time must not go back)" cmp
put "$H"'0,0,0,6,0\n1,0.001,-3,6,0.1\n'
expect "negative speed" "$F:3: speed_kmh -3 is outside 0 … 600 km/h" cmp
put "$H"'0,0,0,6,0\n1,0.001,3,7,0.1\n'
expect "notch out of range" "$F:3: notch 7 is outside -10 … 6 (1 … 6 traction, 0 coast, below 0 brake)" cmp
put "$H"'0,0,0,6,0\n1,-5,3,6,0.1\n'
expect "km not from the origin" "$F:3: km -5 is outside -1 … 20000: not a km from the line's origin" cmp
put "$H"'0,0,0,6,0\n10,0.05,30,6,0.8\n20,0.15,40,6,0.5\n'
expect "fuel_l decreasing" "$F:4: fuel_l 0.5 is below the previous sample's 0.8 (fuel_l is cumulative)" cmp
put "$H"'0,0,0,6,0\n'
expect "one sample" "$F:2: only one sample: a log needs at least two samples at different times" cmp
put "$H"'0,0,0,6,0\n0,0,0,6,0\n'
expect "two samples at the same time" "$F:3: only one sample: a log needs at least two samples at different times" cmp
put "$H"
expect "no samples" "$F:1: no samples: a log needs at least two samples at different times" cmp
# ---- the comments
put '# line = demo\n'"$H"'0,0,0,6,0\n1,0.001,3,6,0.1\n'
expect "# line = another line" "$F:1: recorded for line 'demo', not 'wb-line' as given" cmp
put '# line = wb-line\n# stock = 599\n'"$H"'0,0,0,6,0\n1,0.001,3,6,0.1\n'
expect "# stock = another stock" "$F:2: recorded for stock '599', not '592' as given" cmp
put '# mass_t = abc\n'"$H"'0,0,0,6,0\n1,0.001,3,6,0.1\n'
expect "# mass_t = abc" "$F:1: # mass_t = abc: must be a number in 1 … 100000 t" cmp
put "$H"'0,0,0,6,0\n# wind_kmh = 30\n# wind_from_deg = 400\n1,0.001,3,6,0.1\n'
expect "# wind_from_deg out of range" "$F:4: # wind_from_deg = 400: must be a number in 0 … 360 °" cmp
# ---- against the line and the stock
put "$H"'0,40,0,6,0\n1,40.005,20,6,0.1\n2,40.015,40,6,0.2\n3,40.03,60,6,0.3\n'
expect "km outside the line" "$F:5: km 40.030 at time 3 s is off line 'wb-line' (0 … 32 km): recorded on another line?" cmp
put "$H"'0,0,0,6,0\n1,0.02,100,6,0.1\n2,0.07,200,6,0.2\n3,0.11,150,6,0.3\n'
expect "speed above the train's" "$F:4: speed 200.0 km/h at time 2 s is far above the top speed of stock '592' (140 km/h): recorded on another train?" cmp
put "$H"'0,0,0,6,0\n1,0.004,30,6,0.1\n2,0.01,10,-6,0.2\n3,0.011,0,-6,0.3\n'
expect "brake beyond the stock's" "$F:4: notch -6 at time 2 s is beyond the brake of stock '592' (positions 0 … -4)" cmp
put "$H"'0,1,0,-4,0\n1,1.001,0.5,-4,0.1\n2,1,0,-4,0.2\n'
expect "no motion" "$F:4: no motion in the log: nothing to compare" cmp

# ---- handled: reported on stderr, exit 0, the run still compared
# handled DESC WANT-STDERR-LINE : compare exits 0, prints WANT on stderr and its figures
handled() {
    desc=$1 want=$2
    n=$((n + 1))
    "$E" compare "$F" --line tests/lines/wb-line --stock tests/stock/r1/592 >"$T/out" 2>"$T/err"
    rc=$?
    if [ "$rc" -ne 0 ] || ! grep -qxF "$want" "$T/err" || ! grep -q '^overall  speed RMSE 0\.[0-9]* km/h' "$T/out"; then
        fail "$desc (exit $rc)"
        echo "   want: $want"
        echo "   got:  $(cat "$T/err")"
        grep '^overall' "$T/out" | sed 's/^/         /'
    fi
}
# the clean 1 Hz log (tests/data/wb-none.csv, 5 header lines, row k at line k + 6)
awk -F, 'BEGIN { OFS = "," } NR == 306 || NR == 307 { print } NR == 906 { $2 += 0.8 } NR < 612 || NR > 622 { print }' \
    tests/data/wb-none.csv > "$F"
handled "repeated timestamps, a GPS jump, a gap" \
    "$F: repaired on load: 1 gap(s), 2 repeated timestamp(s), 1 GPS jump(s): repeated timestamp 300 s dropped (line 307); repeated timestamp 301 s dropped (line 309); gap of 12 s before 617 s; GPS jump at 900 s (+0.826 km) dropped; "
awk -F, 'BEGIN { OFS = "," } NR >= 906 && NR < 916 { $2 += 0.8 } { print }' tests/data/wb-none.csv > "$F"
handled "a GPS off by 800 m for 10 s: the rows dropped leave a gap" \
    "$F: repaired on load: 1 gap(s), 0 repeated timestamp(s), 10 GPS jump(s): GPS jump at 900 s (+0.826 km) dropped; GPS jump at 901 s (+0.855 km) dropped; GPS jump at 902 s (+0.881 km) dropped; gap of 11 s before 910 s; "
# a 10 Hz log (km, speed and fuel interpolated, the notch held): thinned to 2 Hz in motion
awk -F, 'BEGIN { OFS = "," } /^#/ || /^time/ { print; next }
         n++ { for (s = 0; s < 10; s++) { a = s / 10
               printf "%.1f,%.5f,%.2f,%s,%.3f\n", t + a, k + a * ($2 - k), v + a * ($3 - v), q, f + a * ($5 - f) } }
         { t = $1; k = $2; v = $3; q = $4; f = $5 } END { print }' tests/data/wb-none.csv > "$F"
handled "a 10 Hz log" "$F: 17341 rows read, 4006 samples kept (12603 closer than 0.5 s thinned, 732 at rest folded)"

echo "logs.sh: $n checks, $fails failed"
[ "$fails" -eq 0 ]
