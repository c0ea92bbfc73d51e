#!/bin/sh
# TTOBench in and out (issue 17): the catalogue of bad track files with their exact
# `FILE:LINE: path.to.field: message` (exit 1, nothing written); what a good file becomes (units,
# the profile, a clothoid cut into pieces, tunnels); the --out rules; every shipped track
# (tests/data/ttobench: the TTOBench tracks, BSD 2-Clause, its LICENSE beside them) imported,
# driven flatout and optimized; a round trip line → export → import; the 592 as a train file.
. tests/sh/lib.sh

D=tests/data/ttobench
M='"metadata":{"id":"t","library version":"TTOBench v1.2"}'
S='"stops":{"unit":"m","values":[0,5000]}'
L='"speed limits":{"units":{"position":"m","velocity":"km/h"},"values":[[0,100]]}'
LU='"units":{"position":"m","velocity":"km/h"}'
GU='"units":{"position":"m","slope":"permil"}'
CU='"units":{"position":"m","radius at start":"m","radius at end":"m"}'
TU='"units":{"position":"m","length":"m","cross section":"m^2"}'

# bad NAME 'JSON' 'MESSAGE AFTER "FILE"' (the JSON on one line: FILE:1: path: message): exit 1, exactly that message, no --out directory, no temporary left
bad() {
    printf '%s' "$2" > "$T/$1.json"
    expect "$1" "$T/$1.json$3" "$E" import ttobench "$T/$1.json" --out "$T/o-$1"
    [ -e "$T/o-$1" ] && fail "$1: $T/o-$1 written"
    ls -a "$T" | grep -q "^\.o-$1\." && fail "$1: a temporary directory left"
}

# ---- the catalogue
bad syntax '{"metadata": {"id": "t",
 "x": ]}' ':2: not valid JSON near '"']}'"
bad short '{"metadata": ' ':1: not valid JSON: the text ends too early'
bad empty '' ':1: empty file: not a TTOBench track (JSON)'
bad array '[1]' ':1: top level: expected an object, found an array'
bad unknown "{$M,$S,$L,\"gradient\":{}}" ':1: gradient: unknown field (expected metadata, altitude, stops, speed limits, gradients, curvatures, tunnels)'
bad nostops "{$M,$L}" ':1: stops: missing (required)'
bad twice "{$M,$S,$S,$L}" ':1: stops: given twice'
bad unit "{$M,\"stops\":{\"unit\":\"ft\",\"values\":[0,5000]},$L}" ":1: stops.unit: 'ft' is not a unit of length (expected m or km)"
bad onestop "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0]},$L}" ':1: stops.values: 1 stop: at least the origin (0) and the terminus are needed'
bad first "{$M,\"stops\":{\"unit\":\"m\",\"values\":[10,5000]},$L}" ':1: stops.values[0]: the first stop (the origin) must be at 0, not 10 m'
bad order "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0,3000,2000,5000]},$L}" ':1: stops.values[2]: 2000 m is not after the previous stop (3000 m)'
bad huge "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0,1e999]},$L}" ':1: stops.values[1]: not a finite number'
bad bool "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0,true]},$L}" ':1: stops.values[1]: expected a number, found true'
bad limstr "{$M,$S,\"speed limits\":{$LU,\"values\":[[0,\"fast\"]]}}" ':1: speed limits.values[0][1]: expected a number, found a string'
bad lim0 "{$M,$S,\"speed limits\":{$LU,\"values\":[[0,100],[1000,0]]}}" ':1: speed limits.values[1][1]: 0 km/h must be above 0 and at most 500 km/h'
bad limend "{$M,$S,\"speed limits\":{$LU,\"values\":[[0,100],[5000,80]]}}" ':1: speed limits.values[1][0]: 5000 m is not before the end of the track (the last stop, 5000 m)'
bad limorder "{$M,$S,\"speed limits\":{$LU,\"values\":[[0,100],[3000,80],[2000,90]]}}" ':1: speed limits.values[2][0]: 2000 m is not after the previous position (3000 m)'
bad limfirst "{$M,$S,\"speed limits\":{$LU,\"values\":[[100,100]]}}" ':1: speed limits.values[0][0]: the first entry must be at position 0, not 100 m'
bad lim3 "{$M,$S,\"speed limits\":{$LU,\"values\":[[0,100,5]]}}" ':1: speed limits.values[0]: expected [position, velocity], found 3 values'
bad limunit "{$M,$S,\"speed limits\":{\"units\":{\"position\":\"m\",\"speed\":\"km/h\"},\"values\":[[0,100]]}}" ':1: speed limits.units.speed: unknown field (expected position, velocity)'
bad steep "{$M,$S,$L,\"gradients\":{$GU,\"values\":[[0,0],[2000,120]]}}" ':1: gradients.values[1][1]: 120 ‰ is steeper than 100 ‰'
bad slopeunit "{$M,$S,$L,\"gradients\":{\"units\":{\"position\":\"m\",\"slope\":\"%\"},\"values\":[[0,0]]}}" ":1: gradients.units.slope: '%' is not a unit of slope (expected permil)"
bad high "{$M,\"altitude\":{\"unit\":\"m\",\"value\":8990},$S,$L,\"gradients\":{$GU,\"values\":[[0,0],[2000,5]]}}" ':1: gradients.values[1][1]: the altitude reaches 9005.0 m at 5000 m (from the altitude and the gradients), outside -500 … 9000 m'
bad r30 "{$M,$S,$L,\"curvatures\":{$CU,\"values\":[[0,\"infinity\",\"infinity\"],[1000,30,30]]}}" ':1: curvatures.values[1][1]: radius 30 m is below 50 m, not a running line'
bad rword "{$M,$S,$L,\"curvatures\":{$CU,\"values\":[[0,\"infinity\",\"straight\"]]}}" ":1: curvatures.values[0][2]: expected a number or \"infinity\", found 'straight'"
bad r0 "{$M,$S,$L,\"curvatures\":{$CU,\"values\":[[0,0,0]]}}" ':1: curvatures.values[0][1]: radius 0 m: a straight is "infinity"'
bad noid "{\"metadata\":{\"library version\":\"TTOBench v1.2\"},$S,$L}" ':1: metadata.id: missing (required)'
bad badid "{\"metadata\":{\"id\":\"St Gallen\",\"library version\":\"TTOBench v1.2\"},$S,$L}" ":1: metadata.id: 'St Gallen' has a character other than letters, digits and '_'"
bad tunnel "{$M,$S,$L,\"tunnels\":{$TU,\"values\":[[4800,500,40]]}}" ':1: tunnels.values[0]: the tunnel ends at 5300 m, beyond the end of the track (5000 m)'
# what the reader takes but the line made from it cannot be (issue 28, finding 10): reported at the
# file's own JSON path, never at the line's temporary directory
bad close "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0,1e-9,5000]},$L}" ':1: stops.values[1]: station at km 1e-12 is 0 m after the one at km 0: a stop and its neighbours must be at least 150 m apart (the stop tolerance)'
bad close2 "{$M,\"stops\":{\"unit\":\"m\",\"values\":[0,4900,5000]},$L}" ':1: stops.values[2]: station at km 5 is 100 m after the one at km 4.9: a stop and its neighbours must be at least 150 m apart (the stop tolerance)'
awk -v m="$M" -v s="$S" -v l="$L" 'BEGIN { printf "{%s,%s,%s,\"gradients\":{\"units\":{\"position\":\"m\",\"slope\":\"permil\"},\"values\":[", m, s, l
    for (i = 0; i < 1000000; i++) printf "%s[%.3f,%d]", i ? "," : "", i * 0.004, i % 3 - 1; printf "]}}" }' > "$T/grad6.json"
expect "10^6 gradients" "$T/grad6.json:1: gradients.values: 1000000 entries: the line's profile takes at most 999999 gradients" \
    "$E" import ttobench "$T/grad6.json" --out "$T/o-grad6"
printf '{"metadata":\000}' > "$T/nul.json"
expect "NUL byte" "$T/nul.json:1: NUL byte in text file (binary data?)" "$E" import ttobench "$T/nul.json" --out "$T/o-nul"
expect "no such file" "$T/none.json: cannot open: No such file or directory" "$E" import ttobench "$T/none.json" --out "$T/o-none"

# ---- a good file: km and m/s units, the profile, a clothoid cut into 10 m pieces, a tunnel
printf '%s' "{\"metadata\":{\"id\":\"XX_Here_There\",\"library version\":\"TTOBench v1.4\",\"license\":\"BSD 2-Clause License\"},
 \"altitude\":{\"unit\":\"m\",\"value\":100},\"stops\":{\"unit\":\"km\",\"values\":[0,2.5,5]},
 \"speed limits\":{\"units\":{\"position\":\"km\",\"velocity\":\"m/s\"},\"values\":[[0,25],[4,20]]},
 \"gradients\":{$GU,\"values\":[[0,0],[2000,5]]},
 \"curvatures\":{$CU,\"values\":[[0,\"infinity\",\"infinity\"],[1000,\"infinity\",500],[1100,500,500],[1500,\"infinity\",\"infinity\"]]},
 \"tunnels\":{$TU,\"values\":[[3000,500,40]]}}" > "$T/good.json"
expect_rc 0 "$E" import ttobench "$T/good.json" --out "$T/good"
G=$T/good
[ "$(grep -v '^#' "$G/profile.csv" | tr '\n' ' ')" = "km,altitude_m 0,100 2,100 5,115 " ] || fail "good: profile $(cat "$G/profile.csv")"
[ "$(grep -v '^#' "$G/speed.csv" | tr '\n' ' ')" = "km,limit_kmh 0,90 4,72 " ] || fail "good: m/s limits $(cat "$G/speed.csv")"
# the clothoid from straight to R 500 m over 1.0 … 1.1 km: curvature (j + ½)/10 / 500 m in piece j
grep -qx '1,1.01,10000' "$G/curves.csv" || fail "good: first clothoid piece"
grep -qx '1.01,1.02,3333.333333' "$G/curves.csv" || fail "good: second clothoid piece"
grep -qx '1.09,1.1,526.3157895' "$G/curves.csv" || fail "good: last clothoid piece"
grep -qx '1.1,1.5,500' "$G/curves.csv" || fail "good: the constant curve"
[ "$(grep -vc '^#' "$G/curves.csv")" = 12 ] || fail "good: 10 pieces + the curve + header"
grep -qx '3,3.5,tunnel 1 (40 m2)' "$G/tunnels.csv" || fail "good: tunnel"
grep -q '^0,Here,,08:00:00,yes$' "$G/stations.csv" || fail "good: origin named from the id"
grep -q '^2.5,Stop 1,' "$G/stations.csv" || fail "good: intermediate stop"
grep -q '^5,There,.*,,yes$' "$G/stations.csv" || fail "good: terminus"
grep -q 'Copyright (c) 2022, Dimitris Kouzoupis' "$G/README.md" || fail "good: the BSD notice in README"
expect_rc 0 "$E" run --line "$G" --stock 592 --driver-model flatout --json
[ "$(jnum late_events "$T/out")" = 0 ] || fail "good: flatout late on its own timetable"

# ---- --out: a foreign directory refused (kept as it was), an earlier import replaced, an empty one taken
mkdir -p "$T/mine" && echo keep > "$T/mine/notes.txt"
expect "--out foreign" "$T/mine: exists, is not empty and is not an earlier import (its line.ini would start '; imported by ecodrive import ttobench' or '… railml'); choose a new or empty --out; nothing written" \
    "$E" import ttobench "$T/good.json" --out "$T/mine"
[ "$(cat "$T/mine/notes.txt")" = keep ] && [ "$(ls "$T/mine")" = notes.txt ] || fail "--out foreign: changed"
cp -r lines/demo "$T/notimport"
expect "--out a line not imported" "$T/notimport: exists, is not empty and is not an earlier import (its line.ini would start '; imported by ecodrive import ttobench' or '… railml'); choose a new or empty --out; nothing written" \
    "$E" import ttobench "$T/good.json" --out "$T/notimport"
expect_rc 0 "$E" import ttobench "$D/00_reference.json" --out "$G"
has "(an earlier import replaced)"
[ -e "$G/curves.csv" ] && fail "--out earlier: curves.csv of the earlier import left"
grep -q '^13.71,Stop 2,' "$G/stations.csv" || fail "--out earlier: not replaced"
ls -a "$T" | grep -q '^\.good\.' && fail "--out earlier: a temporary left"
mkdir "$T/empty"
expect_rc 0 "$E" import ttobench "$D/00_reference.json" --out "$T/empty"
echo x > "$T/afile"
expect "--out a file" "$T/afile: exists and is not a directory; nothing written" "$E" import ttobench "$D/00_reference.json" --out "$T/afile"
bad steep2 "{$M,$S,$L,\"gradients\":{$GU,\"values\":[[0,0],[2000,120]]}}" ':1: gradients.values[1][1]: 120 ‰ is steeper than 100 ‰'
cp "$T/steep2.json" "$T/steep3.json"
expect "bad file over an earlier import" "$T/steep3.json:1: gradients.values[1][1]: 120 ‰ is steeper than 100 ‰" "$E" import ttobench "$T/steep3.json" --out "$G"
grep -q '^13.71,Stop 2,' "$G/stations.csv" || fail "bad file over an earlier import: the import changed"

# ---- arguments
expect_rc 2 "$E" import
expect_rc 2 "$E" import railml2 x --out y
expect_rc 2 "$E" import ttobench --out "$T/x"
expect_rc 2 "$E" import ttobench "$D/00_reference.json"
expect_rc 2 "$E" import ttobench "$D/00_reference.json" --out "$T/x" --margin lots
expect_rc 2 "$E" import ttobench "$D/00_reference.json" --out "$T/x" --depart 25:00
expect_rc 2 "$E" import ttobench "$D/00_reference.json" --out "$T/x" --dwell 10
expect_rc 0 "$E" import --help
has "TRACK.json --out DIR"
expect_rc 0 "$E" import ttobench --help
expect_rc 2 "$E" export ttobench --out "$T/x.json"
expect_rc 2 "$E" export ttobench --line demo --stock 592 --out "$T/x.json"
expect_rc 2 "$E" export ttobench --line demo
expect_rc 2 "$E" export ttobench --line nosuchline --out "$T/x.json"
expect_rc 0 "$E" export --help
[ -e "$T/x" ] || [ -e "$T/x.json" ] && fail "arguments: something written"

# ---- every shipped track: imported, flatout finished on time, optimize keeps the timetable.
# optimize needs a finer grid where a stop lies a few metres past a 100 m grid point (README).
for f in "$D"/*.json; do
    b=$(basename "$f" .json)
    case $b in
    00_reference | CN_*) oo="--dv 0.25" ;;
    SE_*) oo="--dx 0.025" ;;
    *) oo="" ;;
    esac
    expect_rc 0 "$E" import ttobench "$f" --out "$T/tracks/$b"
    expect_rc 0 "$E" run --line "$T/tracks/$b" --stock 592 --driver-model flatout --json
    grep -q '"status":"finished"' "$T/out" || fail "$b: flatout did not finish"
    [ "$(jnum late_events "$T/out")" = 0 ] || fail "$b: flatout late"
    fo=$(jnum fuel_l "$T/out")
    expect_rc 0 "$E" optimize --line "$T/tracks/$b" --stock 592 --no-compare --json $oo
    pf=$(jnum fuel_l "$T/out")
    lt "$pf" "$fo" || fail "$b: the plan ($pf l) uses no less fuel than flatout ($fo l)"
done
# the published figures: St. Gallen–Wil 29 556.1 m, 13 limits 80 … 125 km/h, 238 curvature sections
expect_rc 0 "$E" import ttobench "$D/CH_StGallen_Wil.json" --out "$T/tracks/CH_StGallen_Wil" --json
[ "$(jnum length_km "$T/out")" = 29.5561 ] || fail "St. Gallen–Wil: length"
[ "$(jnum speed_limits "$T/out")" = 13 ] && [ "$(jnum curvature_sections "$T/out")" = 238 ] || fail "St. Gallen–Wil: counts"
[ "$(jnum limit_min_kmh "$T/out")" = 80 ] && [ "$(jnum limit_max_kmh "$T/out")" = 125 ] || fail "St. Gallen–Wil: limits (tracks.csv: 80 … 125)"

# ---- round trip: our line → export → import → the same profile, limits and curves
for l in demo valencia-cuenca; do
    expect_rc 0 "$E" export ttobench --line "$l" --out "$T/$l.json"
    expect_rc 0 "$E" import ttobench "$T/$l.json" --out "$T/rt-$l"
    for fc in profile.csv:2 speed.csv:2 curves.csv:3; do
        file=${fc%:*} nc=${fc#*:}
        # a limit row repeating the one before changes nothing: TTOBench lists changes only
        grep -v '^#' "lines/$l/$file" | awk -F, -v f="$file" 'f != "speed.csv" || NR == 1 || $2 != prev { print } { prev = $2 }' > "$T/a.csv"
        grep -v '^#' "$T/rt-$l/$file" > "$T/b.csv"
        awk -F, -v nc="$nc" -v f="$l/$file" 'NR == FNR { for (k = 1; k <= nc; k++) a[FNR, k] = $k; n = FNR; next }
            { m = FNR; for (k = 1; k <= nc; k++) { d = a[FNR, k] - $k; if (FNR > 1 && (d > 1e-6 || d < -1e-6)) { print f ": row " FNR " column " k ": " a[FNR, k] " vs " $k; bad = 1 } } }
            END { if (n != m) { print f ": " n " rows vs " m; bad = 1 } exit bad }' "$T/a.csv" "$T/b.csv" >&2 || fail "round trip $l/$file"
    done
done
# the timetable made for demo's export is demo's own (tools/retime.py: flatout + 7 %, 30 s dwells)
[ "$(grep -v '^#' "$T/rt-demo/stations.csv" | cut -d, -f3,4 | tr '\n' ' ')" = "$(grep -v '^#' lines/demo/stations.csv | cut -d, -f3,4 | tr '\n' ' ')" ] \
    || fail "round trip demo: the timetable is not demo's"
grep -q '\[13200, -450, -450\]' "$T/demo.json" || fail "export demo: the R 450 curve turns left (headings 61° → 17°)"

# ---- round trip of a real track (issue 25): import → export keeps every curvature section as
# the file has it — the count, the side (a left-hand curve's negative radius), the clothoids —
# and the licence; a line whose curves were edited since is exported from its curves
n=$((n + 1))
SG=tests/data/ttobench/CH_StGallen_Wil.json
expect_rc 0 "$E" import ttobench "$SG" --out "$T/sgw"
expect_rc 0 "$E" export ttobench --line "$T/sgw" --out "$T/CH_StGallen_Wil.json"
[ "$(jq -n --slurpfile a "$SG" --slurpfile b "$T/CH_StGallen_Wil.json" '$a[0].curvatures.values == $b[0].curvatures.values')" = true ] \
    || fail "round trip St. Gallen: curvatures $(jq '.curvatures.values | length' "$SG") sections, $(jq '[.curvatures.values[] | select((.[1] | type) == "number" and .[1] < 0)] | length' "$SG") left-hand → $(jq '.curvatures.values | length' "$T/CH_StGallen_Wil.json"), $(jq '[.curvatures.values[] | select((.[1] | type) == "number" and .[1] < 0)] | length' "$T/CH_StGallen_Wil.json")"
[ "$(jq -r .metadata.license "$T/CH_StGallen_Wil.json")" = "$(jq -r .metadata.license "$SG")" ] || fail "round trip St. Gallen: the licence"
n=$((n + 1))
sed -i '3s/,[0-9.]*$/,9999/' "$T/sgw/curves.csv"
expect_rc 0 "$E" export ttobench --line "$T/sgw" --out "$T/edited.json"
grep -q '9999' "$T/edited.json" || fail "an edited line exported from its curves"

# ---- a TTOBench journey (v1.5 timing windows) as the timetable (issue 25): a stop's latest
# arrival and earliest departure, a passing window's latest time, a speed-only point left out
n=$((n + 1))
J=tests/data/ttobench/journeys/CH_StGallen_Wil_Test_01.json
expect_rc 0 "$E" import ttobench "$SG" --journey "$J" --out "$T/sgj" --depart 07:30
want='0,StGallen,,07:30:00,yes
10,Timing point 1,,07:38:00,no
14,Stop 2,07:41:00,07:42:00,yes
29.5561,Wil,07:53:00,,yes'
[ "$(grep -v '^#' "$T/sgj/stations.csv" | tail -n +2)" = "$want" ] || fail "journey: stations.csv: $(cat "$T/sgj/stations.csv")"
expect_rc 0 "$E" run --line "$T/sgj" --driver-model flatout --json
[ "$(jq -r .status "$T/out")" = finished ] && [ "$(jq .late_events "$T/out")" = 0 ] || fail "journey: flatout on it: $(cat "$T/out")"
# bad journeys: FILE: path: message, exit 1, nothing written
jbad() {
    n=$((n + 1))
    jq "$2" "$J" > "$T/jb.json"
    out=$("$E" import ttobench "$SG" --journey "$T/jb.json" --out "$T/o-j" 2>&1 >/dev/null); rc=$?
    [ $rc = 1 ] && [ "$out" = "$T/jb.json:$3" ] || fail "journey $1: exit $rc: $out"
    [ -e "$T/o-j" ] && fail "journey $1: written"
}
jbad "another track" '.metadata["associated track"] = "CH_Fribourg_Bern"' "4: metadata.associated track: 'CH_Fribourg_Bern' is not this track ('CH_StGallen_Wil')"
jbad "going back" '.["timing points"].values[2][0] = 9000' "32: timing points.values[2]: position 9000 m is before the previous point's 10000 m"
jbad "a window upside down" '.["timing points"].values[1][1] = 500' "25: timing points.values[1]: a lower constraint above its upper one, or a negative one"
jbad "a lone stopping point" 'del(.["timing points"].values[3])' "32: timing points.values[2]: a stop on the way is two stopping points at one position (its arrival, then its departure)"
jbad "not ending at the end" '.["timing points"].values[5][0] = 25000' "17: timing points.values: the first and the last point must be stopping points (speeds 0) at the track's ends, 0 and 29556.1 m"
jbad "an unknown unit" '.["timing points"].units["upper time constraint"] = "ms"' "13: timing points.units.upper time constraint: 'ms' is not a unit of time (expected s or min or h)"
printf '{"metadata": ' > "$T/cut.json" # the text ends too early: the journey's and the train's reader say it
expect "a journey cut short" "$T/cut.json: not valid JSON: not a TTOBench journey" \
    "$E" import ttobench "$SG" --journey "$T/cut.json" --out "$T/o-jcut"
expect "a train cut short" "$T/cut.json: not valid JSON: not a TTOBench train" \
    "$E" import ttobench-train "$T/cut.json" --stock 592 --out "$T/o-tcut"
n=$((n + 1)); out=$("$E" import railml tests/data/railml/minimal.xml --journey "$J" --out "$T/o-r" 2>&1); rc=$?
[ $rc = 2 ] || fail "railml --journey: exit $rc: $out"

# ---- the 592 as a TTOBench train
expect_rc 0 "$E" export ttobench --stock 592 --out "$T/592.json"
tr -d ' \t\n' < "$T/592.json" > "$T/592.flat"
grep -q '"mass":{"unit":"kg","value":135000}' "$T/592.flat" || fail "train: mass"
grep -q '"rho":{"unit":"%","value":5.337037}' "$T/592.flat" || fail "train: rho = 7.205 / 135"
f6=$(awk -F, '!/^#/ && NR > 1 && $7 + 0 > m { m = $7 + 0 } END { print m }' stock/592/traction.csv)
grep -q "\"maxtractionforce\":{\"unit\":\"kN\",\"value\":$f6}" "$T/592.flat" || fail "train: max traction force (traction.csv n6: $f6)"
grep -q '"rollingresistancer0":{"unit":"kN","value":3.216}' "$T/592.flat" || fail "train: r0"
grep -q '"rollingresistancer2":{"unit":"kN/(km/h)^2","value":0.000244}' "$T/592.flat" || fail "train: r2"
grep -q 'thenotchfueltablespergear' "$T/592.flat" || fail "train: the note of what TTOBench cannot carry"

# ---- a TTOBench train's length and comfort limits (issue 25, finding 8): read onto a copy of the
# 592 ([unit] length_m, [limits]), honoured by the engine (checked against a hand calculation),
# written back by export
tv() { printf '{"unit":"%s","value":%s}' "$1" "$2"; }
TRAIN="\"metadata\":{\"id\":\"X_Comfort\",\"library version\":\"TTOBench v1.5\"},\"mass\":$(tv kg 135000),\"max speed\":$(tv km/h 140),\"max traction power\":$(tv kW 747),\"max reg braking power\":$(tv W 1),\"max traction force\":$(tv kN 103),\"max reg braking force\":$(tv N 1),\"rolling resistance r0\":$(tv kN 3.216),\"rolling resistance r1\":$(tv 'kN/(km/h)' 0.03291),\"rolling resistance r2\":$(tv 'kN/(km/h)^2' 0.000244)"
printf '{%s,"length":%s,"max acceleration":%s,"max deceleration":%s}' "$TRAIN" "$(tv m 58.6)" "$(tv m/s^2 0.2)" "$(tv m/s^2 0.3)" > "$T/X_Comfort.json"
expect_rc 0 "$E" import ttobench-train "$T/X_Comfort.json" --stock 592 --out "$T/comfort"
has "length 58.6 m, max acceleration 0.2 m/s2, max deceleration 0.3 m/s2"
grep -qx 'length_m = 58.6' "$T/comfort/unit.ini" && grep -qx 'max_accel_ms2 = 0.2' "$T/comfort/unit.ini" \
    && grep -qx 'max_decel_ms2 = 0.3' "$T/comfort/unit.ini" && cmp -s stock/592/traction.csv "$T/comfort/traction.csv" \
    || fail "train: the stock copy: $(grep -v '^;' "$T/comfort/unit.ini" | tr '\n' ' ')"
# level track, full traction from rest: the 592 could do 0.72 m/s² (103 kN / 142.2 t); capped at
# a = 0.2 m/s² the speed after x m is sqrt(2·0.2·x): 22.768 km/h at 100 m, 31.62 s (v / a);
# braking at −4 (102 kN, 0.72 m/s²) capped at 0.3 m/s² with the resistance in
printf 'km,notch\n0,6\n3,-4\n' > "$T/c.csv"
expect_rc 0 "$E" run --line test-flat --stock "$T/comfort" --script "$T/c.csv" --trace "$T/c-tr.csv" --dx 0.1
awk -F, '!/^#/ && $1 == "0.1000" { print $5, $8 }' "$T/c-tr.csv" | grep -qx '22.768 31.62' || fail "train: 0.2 m/s²: at 100 m $(awk -F, '$1 == "0.1000"' "$T/c-tr.csv")"
awk -F, '$1 ~ /^[0-9]/ && ($18 > 0.2000001 || $18 < -0.3000001) { bad = bad " " $1 ":" $18 } END { if (bad) { print bad; exit 1 } }' "$T/c-tr.csv" \
    || fail "train: an acceleration outside −0.3 … 0.2 m/s²"
awk -F, '!/^#/ && $4 == "-4" && $5 > 1 { print $18 }' "$T/c-tr.csv" | sort -u | grep -qx -- '-0.3000' || fail "train: braking at −4 is not −0.3 m/s²: $(awk -F, '$4 == "-4"' "$T/c-tr.csv" | head -3)"
# the virtual drivers brake within it and still stop at the terminus; the 592 itself is unchanged
expect_rc 0 "$E" run --line test-flat --stock "$T/comfort" --driver-model flatout --json
[ "$(jq -c '[.status, .distance_km, .missed_stops]' "$T/out")" = '["finished",10,0]' ] || fail "train: flatout with the limits: $(head -c 200 "$T/out")"
expect_rc 0 "$E" export ttobench --stock "$T/comfort" --out "$T/X_Comfort_out.json"
[ "$(jq -c '[.length.value, .["max acceleration"], .["max deceleration"]]' "$T/X_Comfort_out.json")" = '[58.6,{"unit":"m/s^2","value":0.2},{"unit":"m/s^2","value":0.3}]' ] \
    || fail "train: export: $(jq -c '[.length, .["max acceleration"], .["max deceleration"]]' "$T/X_Comfort_out.json")"
printf '{%s,"max acceleration":%s}' "$TRAIN" "$(tv m/s2 0.2)" > "$T/badunit.json"
expect "train: a bad unit" "$T/badunit.json:1: max acceleration.unit: 'm/s2' is not a unit of acceleration (expected m/s^2)" \
    "$E" import ttobench-train "$T/badunit.json" --stock 592 --out "$T/o-badunit"
printf '{%s,"max deceleration":%s}' "$TRAIN" "$(tv m/s^2 0)" > "$T/bad0.json"
expect "train: a limit of 0" "$T/bad0.json:1: max deceleration.value: 0 is outside 0.01 … 10 (m/s^2)" \
    "$E" import ttobench-train "$T/bad0.json" --stock 592 --out "$T/o-bad0"

echo "ttobench: $n bad-input cases, $fails failures"
[ "$fails" -eq 0 ]
