#!/bin/sh
# railML 3.x in (issue 17 part C): the three home-made samples of tests/data/railml imported (what
# each becomes, figure by figure), driven flatout headless and optimized; the catalogue of files
# outside the subset or malformed, each with its exact `FILE:LINE: message` (exit 1, nothing
# written, no temporary left); XML parsed without entities or network; the --out rules.
. tests/sh/lib.sh

D=tests/data/railml
NS='xmlns="https://www.railml.org/schemas/3.2" version="3.2"'
# mk NAME [NET] [GEO] [OPS] [SPD]: a 6-line file, one part per line (2 net, 3 geometry, 4 stations, 5 speeds)
NET0='<netElement id="ne1" length="5000"/>'
OPS0='<operationalPoint id="a"><name name="A"/><spotLocation id="as" netElementRef="ne1" intrinsicCoord="0"/></operationalPoint><operationalPoint id="b"><name name="B"/><spotLocation id="bs" netElementRef="ne1" intrinsicCoord="1"/></operationalPoint>'
loc() { printf '<linearLocation id="l%s"><associatedNetElement netElementRef="%s" intrinsicCoordBegin="%s" intrinsicCoordEnd="%s"/></linearLocation>' "$1" "${4:-ne1}" "$2" "$3"; }
SPD0="<speedSection id=\"s1\" maxSpeed=\"100\">$(loc s1 0 1)</speedSection>"
mk() {
    printf '<railML %s><infrastructure id="i">\n<topology><netElements>%s</netElements></topology>\n<geometry>%s</geometry>\n<functionalInfrastructure><operationalPoints>%s</operationalPoints>\n<speeds>%s</speeds></functionalInfrastructure>\n</infrastructure></railML>\n' \
        "$NS" "${2:-$NET0}" "${3-}" "${4:-$OPS0}" "${5-$SPD0}" > "$T/$1.xml"
}
# bad NAME 'MESSAGE AFTER "FILE"' (the file $T/NAME.xml made before): exit 1, that message, nothing written
bad() {
    expect "$1" "$T/$1.xml$2" "$E" import railml "$T/$1.xml" --out "$T/o-$1"
    [ -e "$T/o-$1" ] && fail "$1: $T/o-$1 written"
    ls -a "$T" | grep -q "^\.o-$1\." && fail "$1: a temporary directory left"
}

# ---- the catalogue
printf '<railML %s>\n<infrastructure>\n</railML>\n' "$NS" > "$T/syntax.xml"
bad syntax ':3: not well-formed XML: Opening and ending tag mismatch: infrastructure line 2 and railML'
: > "$T/empty.xml"
bad empty ':1: empty file: not a railML file (XML)'
printf '<?xml version="1.0"?>\n<!DOCTYPE railML [\n<!ENTITY a "aaaaaaaaaa">\n<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">\n]>\n<railML %s>&b;</railML>\n' "$NS" > "$T/entities.xml"
bad entities ':2: a DOCTYPE (document type declaration, with its entities) is outside the subset: railML files have none'
printf '<?xml version="1.0"?>\n<!DOCTYPE railML SYSTEM "http://127.0.0.1:9/railml.dtd">\n<railML %s/>\n' "$NS" > "$T/external.xml"
bad external ':2: a DOCTYPE (document type declaration, with its entities) is outside the subset: railML files have none'
printf '<?xml version="1.0"?>\n<railml xmlns="http://www.railml.org/schemas/2013" version="2.2">\n<infrastructure/></railml>\n' > "$T/root.xml"
bad root ":3: no track (infrastructure/tracks/track): nothing to place the line on"
printf '<?xml version="1.0"?>\n<railML xmlns="http://www.railml.org/schemas/2013" version="2.2">\n<infrastructure/></railML>\n' > "$T/v2.xml"
bad v2 ":2: namespace 'http://www.railml.org/schemas/2013' is not railML 3 (https://www.railml.org/schemas/3.x): railML 2 and others are outside the subset"
mk twonets "$NET0<netElement id=\"ne2\" length=\"3000\"/>"
bad twonets ':2: netElement ne2: a second netElement: the subset is one netElement (one track, the line along it)'
mk nolength '<netElement id="ne1"/>'
bad nolength ':2: netElement ne1: no length (m, required here)'
mk vertarc '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"arc\" radius=\"8000\">$(loc g1 0 1)</gradientCurve></gradientCurves>"
bad vertarc ":3: gradientCurve g1: curveType 'arc' is outside the subset (straight, with a constant gradient; vertical arcs are not read)"
mk steep '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"120\">$(loc g1 0 1)</gradientCurve></gradientCurves>"
bad steep ':3: gradientCurve g1: gradient 120 ‰ is steeper than 100 ‰'
mk ggap '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"2\">$(loc g1 0 0.4)</gradientCurve><gradientCurve id=\"g2\" curveType=\"straight\" gradient=\"3\">$(loc g2 0.5 1)</gradientCurve></gradientCurves>"
bad ggap ':3: gradientCurve g2: begins at 2500 m, but g1 ends at 2000 m: the gradientCurves must cover the line from 0 to 5000 m without a gap'
mk gshort '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"2\">$(loc g1 0 0.9)</gradientCurve></gradientCurves>"
bad gshort ":3: gradientCurve g1: ends at 4500 m, before the netElement's end (5000 m): the gradientCurves must cover the line from 0 to its end"
mk glen '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"2\" length=\"4000\">$(loc g1 0 1)</gradientCurve></gradientCurves>"
bad glen ':3: gradientCurve g1: length 4000 m, but its location spans 5000 m (0 … 5000 m)'
mk gnan '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"steep\">$(loc g1 0 1)</gradientCurve></gradientCurves>"
bad gnan ":3: gradientCurve g1: gradient 'steep' is not a number"
mk clothoid '' "<horizontalCurves><horizontalCurve id=\"h1\" curveType=\"clothoide\" length=\"100\">$(loc h1 0.2 0.22)</horizontalCurve></horizontalCurves>"
bad clothoid ":3: horizontalCurve h1: curveType 'clothoide' is outside the subset (arc, straight; transition curves are not read)"
mk r30 '' "<horizontalCurves><horizontalCurve id=\"h1\" curveType=\"arc\" radius=\"-30\">$(loc h1 0.2 0.22)</horizontalCurve></horizontalCurves>"
bad r30 ':3: horizontalCurve h1: radius -30 m is below 50 m, not a running line (an arc'"'"'s radius is not 0)'
mk hover '' "<horizontalCurves><horizontalCurve id=\"h1\" curveType=\"arc\" radius=\"500\">$(loc h1 0.2 0.4)</horizontalCurve><horizontalCurve id=\"h2\" curveType=\"arc\" radius=\"700\">$(loc h2 0.3 0.5)</horizontalCurve></horizontalCurves>"
bad hover ':3: horizontalCurve h2: begins at 1500 m, inside horizontalCurve h1 (1000 … 2000 m): overlaps are outside the subset'
mk othernet '' "<horizontalCurves><horizontalCurve id=\"h1\" curveType=\"arc\" radius=\"500\">$(loc h1 0.2 0.4 ne9)</horizontalCurve></horizontalCurves>"
bad othernet ":3: horizontalCurve h1: on netElement 'ne9', not the line's netElement 'ne1' (the subset is one netElement)"
mk reverse '' "<horizontalCurves><horizontalCurve id=\"h1\" curveType=\"arc\" radius=\"500\">$(loc h1 0.4 0.2)</horizontalCurve></horizontalCurves>"
bad reverse ":3: horizontalCurve h1: begins at 2000 m and ends at 1000 m: a location against the netElement's direction, or of no length, is outside the subset"
mk sover '' '' "$OPS0" "$SPD0<speedSection id=\"s2\" maxSpeed=\"60\">$(loc s2 0.5 1)</speedSection>"
bad sover ':5: speedSection s2: begins at 2500 m, inside speedSection s1 (0 … 5000 m): overlaps are outside the subset'
mk nospeed '' '' "$OPS0" ''
bad nospeed ':1: no speedSection (infrastructure/functionalInfrastructure/speeds/speedSection): the line needs its limits'
mk speed0 '' '' "$OPS0" "<speedSection id=\"s1\" maxSpeed=\"0\">$(loc s1 0 1)</speedSection>"
bad speed0 ':5: speedSection s1: maxSpeed 0 km/h must be above 0 and at most 500 km/h'
mk noloc '' '' "$OPS0" '<speedSection id="s1" maxSpeed="80"/>'
bad noloc ':5: speedSection s1: 0 linearLocations (the subset places it by exactly one)'
mk profile '' '' "$OPS0" "<speedSection id=\"s1\" maxSpeed=\"80\">$(loc s1 0 1)<validForSpeedProfile ref=\"sp1\"/></speedSection>"
bad profile ':5: speedSection s1: validForSpeedProfile: speed profiles (limits for some trains only) are outside the subset'
mk oneop '' '' '<operationalPoint id="a"><name name="A"/><spotLocation id="as" netElementRef="ne1" intrinsicCoord="0"/></operationalPoint>'
bad oneop ':1: 1 operationalPoints (functionalInfrastructure/operationalPoints/operationalPoint): the line needs its two ends at least'
mk opstart '' '' '<operationalPoint id="a"><name name="A"/><spotLocation id="as" netElementRef="ne1" intrinsicCoord="0.1"/></operationalPoint><operationalPoint id="b"><name name="B"/><spotLocation id="bs" netElementRef="ne1" intrinsicCoord="1"/></operationalPoint>'
bad opstart ":4: operationalPoint 'A': the first is at 500 m; the subset needs one at the netElement's start (0 m), where the line begins"
mk opnoloc '' '' '<operationalPoint id="a"><name name="A"/></operationalPoint>'
bad opnoloc ':4: operationalPoint a: 0 spotLocations (the subset places it by exactly one)'
# what the subset takes but the line made from it cannot be (issue 28, finding 10): reported at the
# element's own line, never at the line's temporary directory (the operational points one a line)
op() { printf '<operationalPoint id="%s"><name name="%s"/><spotLocation id="%ss" netElementRef="ne1" intrinsicCoord="%s"/></operationalPoint>' "$1" "$1" "$1" "$2"; }
mk opclose '' '' "$(op A 0)
$(op B 0.5)
$(op C 0.52)
$(op D 1)"
bad opclose ':6: station at km 2.6 is 100 m after the one at km 2.5: a stop and its neighbours must be at least 150 m apart (the stop tolerance)'
printf '<railML>\000</railML>' > "$T/nul.xml"
bad nul ':1: NUL byte in text file (binary data?)'
truncate -s 65M "$T/huge.xml"
bad huge ': 68157440 bytes: larger than 64 MiB, refused'
expect "no such file" "$T/none.xml: cannot open: No such file or directory" "$E" import railml "$T/none.xml" --out "$T/o-none"
# a line the stock cannot run: 100 ‰ for 5 km (the 592 stalls), refused by the import's own flatout check
mk stall '' "<gradientCurves><gradientCurve id=\"g1\" curveType=\"straight\" gradient=\"100\">$(loc g1 0 1)</gradientCurve></gradientCurves>"
expect_rc 1 "$E" import railml "$T/stall.xml" --out "$T/o-stall"
grep -q "stall.xml: the flatout driver of 592 stalls at km" "$T/err" || fail "stall: $(cat "$T/err")"
[ -e "$T/o-stall" ] && fail "stall: written"

# ---- the samples, figure by figure (the expected rows worked by hand from the files)
expect_rc 0 "$E" import railml "$D/curves-3stations.xml" --out "$T/c3"
has "12.000 km, 3 stations, altitude 0.0 … 32.0 m, 2 limits 80 … 100 km/h, 3 gradient curves, 2 arcs"
# 0 ‰ to 2 km, +8 ‰ over 4 km (+32 m), −5 ‰ over 6 km (−30 m)
[ "$(grep -v '^#' "$T/c3/profile.csv" | tr '\n' ' ')" = "km,altitude_m 0,0 2,0 6,32 12,2 " ] || fail "c3: profile $(cat "$T/c3/profile.csv")"
[ "$(grep -v '^#' "$T/c3/speed.csv" | tr '\n' ' ')" = "km,limit_kmh 0,100 7.2,80 " ] || fail "c3: limits"
# arcs 0.25 … 0.3 and 0.75 … 0.8 of 12 km, the left-hand one's sign dropped; the straight not a row
[ "$(grep -v '^#' "$T/c3/curves.csv" | tr '\n' ' ')" = "from_km,to_km,radius_m 3,3.6,450 9,9.6,800 " ] || fail "c3: curves"
[ "$(grep -v '^#' "$T/c3/stations.csv" | cut -d, -f1,2,5 | tr '\n' ' ')" = "km,name,stop 0,Altdorf,yes 6,Mittelberg,yes 12,Neustadt,yes " ] || fail "c3: stations"
grep -qx 'name = Altdorf – Neustadt (railML)' "$T/c3/line.ini" || fail "c3: name"
grep -q '^; imported by ecodrive import railml from curves-3stations.xml' "$T/c3/line.ini" || fail "c3: line.ini mark"
grep -q 'CC BY-NC-ND 4.0' "$T/c3/README.md" || fail "c3: the licence note"
expect_rc 0 "$E" import railml "$D/speeds-linear.xml" --out "$T/sl" --json
[ "$(jnum speed_limits "$T/out")" = 5 ] && [ "$(jnum length_km "$T/out")" = 8 ] || fail "sl: counts"
# measures 24500 … 32500 less the netElement's start (24500); given out of order
[ "$(grep -v '^#' "$T/sl/speed.csv" | tr '\n' ' ')" = "km,limit_kmh 0,40 0.8,70 3,90 5.5,60 7.2,30 " ] || fail "sl: limits $(cat "$T/sl/speed.csv")"
[ "$(grep -v '^#' "$T/sl/profile.csv" | tr '\n' ' ')" = "km,altitude_m 0,0 8,0 " ] || fail "sl: level"
[ -e "$T/sl/curves.csv" ] && fail "sl: a curves.csv for a straight line"
# a comma in a name becomes ';' (stations.csv); no <name>: the id
[ "$(grep -v '^#' "$T/sl/stations.csv" | cut -d, -f1,2 | tr '\n' ' ')" = "km,name 0,Port; Quay 8,opB " ] || fail "sl: station names"
expect_rc 0 "$E" import railml "$D/minimal.xml" --out "$T/mini"
[ "$(grep -v '^#' "$T/mini/speed.csv" | tr '\n' ' ')" = "km,limit_kmh 0,100 " ] || fail "mini: limit"

# ---- driven headless and optimized: flatout finishes on the made timetable; the plan burns less
for l in c3 sl mini; do
    expect_rc 0 "$E" run --line "$T/$l" --stock 592 --driver-model flatout --json
    grep -q '"status":"finished"' "$T/out" || fail "$l: flatout did not finish"
    [ "$(jnum late_events "$T/out")" = 0 ] || fail "$l: flatout late on its own timetable"
    fo=$(jnum fuel_l "$T/out")
    expect_rc 0 "$E" optimize --line "$T/$l" --stock 592 --no-compare --json
    pf=$(jnum fuel_l "$T/out")
    lt "$pf" "$fo" || fail "$l: the plan ($pf l) uses no less fuel than flatout ($fo l)"
    echo "   $l: flatout $fo l, plan $pf l"
done

# ---- a long line (issue 28, finding 10: lines over ≈ 3 500 km were refused, their times past 47 h):
# 10 000 km, the subset's bound, imports; 4 000 km at 80 km/h (its terminus at 62:26:30) is driven end
# to end headless
long() { # long NAME LENGTH_M
    printf '<railML %s><infrastructure id="i">\n<topology><netElements><netElement id="ne1" length="%s"/></netElements></topology>\n<functionalInfrastructure><operationalPoints>%s%s%s</operationalPoints>\n<speeds><speedSection id="s1" maxSpeed="80">%s</speedSection></speeds></functionalInfrastructure>\n</infrastructure></railML>\n' \
        "$NS" "$2" "$(op A 0)" "$(op M 0.5)" "$(op B 1)" "$(loc s1 0 1)" > "$T/$1.xml"
}
long far 10000000
expect_rc 0 "$E" import railml "$T/far.xml" --out "$T/far"
has "10000.000 km, 3 stations"
[ "$(tail -1 "$T/far/stations.csv")" = "10000,B,144:02:30,,yes" ] || fail "10 000 km: terminus $(tail -1 "$T/far/stations.csv")"
long f4 4000000
expect_rc 0 "$E" import railml "$T/f4.xml" --out "$T/f4"
expect_rc 0 "$E" run --line "$T/f4" --stock 592 --driver-model coast --dx 1 --json
[ "$(jq -c '[.status, .distance_km, .missed_stops, .timing[1].scheduled]' "$T/out")" = '["finished",4000,0,"62:26:30"]' ] \
    || fail "4 000 km driven: $(head -c 300 "$T/out")"

# ---- --out: an earlier import (of either format) replaced, a bad file over it changes nothing
expect_rc 0 "$E" import railml "$D/minimal.xml" --out "$T/c3"
has "(an earlier import replaced)"
[ -e "$T/c3/curves.csv" ] && fail "--out earlier: curves.csv of the earlier import left"
expect_rc 0 "$E" import ttobench tests/data/ttobench/00_reference.json --out "$T/c3"
expect_rc 0 "$E" import railml "$D/curves-3stations.xml" --out "$T/c3"
grep -q '^6,Mittelberg,' "$T/c3/stations.csv" || fail "--out: a TTOBench import not replaced by a railML one"
expect "bad file over an earlier import" "$T/steep.xml:3: gradientCurve g1: gradient 120 ‰ is steeper than 100 ‰" \
    "$E" import railml "$T/steep.xml" --out "$T/c3"
grep -q '^6,Mittelberg,' "$T/c3/stations.csv" || fail "bad file over an earlier import: changed"
cp -r lines/demo "$T/notimport"
expect "--out a line not imported" "$T/notimport: exists, is not empty and is not an earlier import (its line.ini would start '; imported by ecodrive import railml' or '… ttobench'); choose a new or empty --out; nothing written" \
    "$E" import railml "$D/minimal.xml" --out "$T/notimport"
cmp -s lines/demo/stations.csv "$T/notimport/stations.csv" || fail "--out a line not imported: changed"

# ---- railML 2.4 (issue 25): the same subset on one track; the 3.2 sample said in railML 2 becomes
# the same line, row for row; driven; its own bad files
D2=$D/v2
expect_rc 0 "$E" import railml "$D2/curves-3stations.xml" --out "$T/v2c3"
expect_rc 0 "$E" import railml "$D/curves-3stations.xml" --out "$T/v3c3"
for f in profile.csv speed.csv curves.csv stations.csv; do
    n=$((n + 1))
    [ "$(grep -v '^#' "$T/v2c3/$f")" = "$(grep -v '^#' "$T/v3c3/$f")" ] || fail "railML 2.4: $f differs from the 3.2 sample's: $(grep -v '^#' "$T/v2c3/$f" | head -5)"
done
n=$((n + 1))
expect_rc 0 "$E" run --line "$T/v2c3" --stock 592 --driver-model flatout --json
[ "$(jq -r .status "$T/out")" = finished ] && [ "$(jq .late_events "$T/out")" = 0 ] || fail "railML 2.4: flatout: $(cat "$T/out")"
bad2() { # bad2 NAME 'SED' 'MESSAGE AFTER FILE'
    sed "$2" "$D2/curves-3stations.xml" > "$T/$1.xml"
    bad "$1" "$3"
}
bad2 v2twotracks 's#</tracks>#<track id="tr2"/></tracks>#' ":39: track tr2: a second track: the subset is one track (the line along it)"
bad2 v2noend '/<trackEnd/d' ":10: track tr1: no trackTopology/trackBegin and trackEnd: the track's length is unknown"
bad2 v2vmax 's/vMax="80"/vMax="ETCS"/' ":22: speedChange sc2: vMax 'ETCS' is not a number"
bad2 v2speed0 's/vMax="100"/vMax="0"/' ":21: speedChange sc1: vMax 0 km/h must be above 0 and at most 500 km/h"
bad2 v2nospeed0 's/id="sc1" pos="0"/id="sc1" pos="100"/' ":21: speedChange sc1: the first is at 100 m; the subset needs one at the track's begin (0 m), so the line's start has a value"
bad2 v2twice 's/id="sc2" pos="7200"/id="sc2" pos="0"/' ":22: speedChange sc2: at 0 m, the place of speedChange sc1: two speedChanges at one place"
bad2 v2dir 's/id="sc2" pos="7200" dir="up"/id="sc2" pos="7200" dir="sideways"/' ":22: speedChange sc2: dir 'sideways' (expected up, down or both)"
bad2 v2steep 's/slope="8"/slope="120"/' ":27: gradientChange gc2: slope 120 ‰ is steeper than 100 ‰"
bad2 v2r30 's/radius="800"/radius="30"/' ":34: radiusChange rc4: radius 30 m is below 50 m, not a running line (0 is straight)"
bad2 v2outside 's/id="rc4" pos="9000"/id="rc4" pos="13000"/' ":34: radiusChange rc4: pos 13000 m is outside the netElement (0 … 12000 m)"
bad2 v2noocp 's/ocpRef="ocp2"/ocpRef="ocp9"/' ":15: crossSection cs2: ocpRef 'ocp9' is no ocp of infrastructure/operationControlPoints"
bad2 v2end 's/id="cs3" pos="12000"/id="cs3" pos="11000"/' ":16: ocp 'Neustadt' at 11000 m: the subset needs an ocp at each end of the track (0 and 12000 m), where the line begins and ends"
bad2 v2version 's/version="2.4"/version="1.1"/' ":6: version '1.1': a railml root is railML 2.x (2.4)"
bad2 v2ns 's#https://www.railml.org/schemas/2018#http://example.org/rail#' ":6: namespace 'http://example.org/rail' is not railML 2 (https://www.railml.org/schemas/2018 for 2.4)"

# ---- arguments
expect_rc 2 "$E" import railml "$D/minimal.xml"
expect_rc 0 "$E" import --help
has "import railml FILE.xml --out DIR"
expect_rc 2 "$E" export railml --line demo --out "$T/x.xml"

echo "railml: $n bad-input cases, $fails failures"
[ "$fails" -eq 0 ]
