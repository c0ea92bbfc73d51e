#!/bin/sh
# Issue 13, the trainer's desk (analysis side), on a real store of real runs on the shipped
# lines: `scores report` section by section (delays and stop errors as the timing table
# stores them, fuel per section adding up to the run's fuel, the plan per section adding up
# to the `plan` reference the runs were scored against, '—' for a run without a trace) and
# --json; `scores diff` (refused across line content, other options said); --since/--until/
# --driver/--line on report, history and export against counts made by sqlite3 itself; the
# trend over dates against the least-squares slope computed here with awk; tables aligned by
# display width.  All of it fails with main's 018ed1f binary (no diff, no report --json, no
# --since, a trend per run).
set -u
. tests/sh/lib.sh
lsan_ignore_fontconfig # the PDF and the desk page draw through cairo
DB="$T/desk.db"
printf 'km,notch\n0,0\n' >"$T/zero.csv"
q() { sqlite3 "$DB" "$1"; }

expect_rc 0 "$E" run --line demo --driver-model flatout --driver Ana --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.95 --driver Ana --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Ana --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model coast --vt 0.95 --driver "李明" --db "$DB"
expect_rc 0 "$E" run --line demo --driver-model coast --dx 0.05 --driver "李明" --db "$DB"
expect_rc 0 "$E" run --line demo --script "$T/zero.csv" --driver Zero --db "$DB"
expect_rc 0 "$E" run --line test-flat --driver-model coast --driver Ana --db "$DB"
[ "$(q 'SELECT count(*) FROM runs')" = 7 ] || fail "7 runs expected"
# the dates a trainer's store spans (the runs were made seconds apart): Ana's three demo runs
# a week apart, 李明's two a day apart, all in March 2026
ana=$(q "SELECT id FROM runs WHERE driver='Ana' AND line_id='demo' ORDER BY date, rowid")
i=0
for id in $ana; do
    q "UPDATE runs SET date = '2026-03-$(printf %02d $((1 + 7 * i)))T08:00:00.000Z' WHERE id = '$id'"
    i=$((i + 1))
done
q "UPDATE runs SET date = '2026-03-20T09:00:00.000Z' WHERE driver='李明' AND options LIKE '%\"dx_km\":0.1,%'"
q "UPDATE runs SET date = '2026-03-21T09:00:00.000Z' WHERE driver='李明' AND options LIKE '%\"dx_km\":0.05,%'"
q "UPDATE runs SET date = '2026-03-25T10:00:00.000Z' WHERE driver='Zero'"
q "UPDATE runs SET date = '2026-04-02T10:00:00.000Z' WHERE line_id='test-flat'"

# --- report --json: header, drivers, runs with sections, statistics (issue 27: within the report's
#     group: 李明's --dx 0.05 run is shown, in_group false, not counted)
expect_rc 0 "$E" scores report --line demo --db "$DB" --json
cp "$T/out" "$T/report.json"
jq -e '.line == "demo" and (.line_hash | length) == 16 and .stock == "592" and (.options | type) == "object"
       and (.policy_hash | length) == 16 and ([.drivers[].driver] == ["Ana", "Zero", "李明"])
       and .statistics.runs == 5 and .statistics.finished == 4 and .statistics.other_groups == 1
       and .statistics.drivers == 3 and .statistics.trend.kind == "mean_of_driver_trends"' "$T/report.json" \
    >/dev/null || fail "report --json header/drivers/statistics: $(head -c 600 "$T/report.json")"
# the plan per section adds up to the plan reference the runs were scored against
ref=$(q "SELECT ref_fuel_l FROM runs WHERE ref_kind='plan' AND driver='Ana' LIMIT 1")
jq -e --argjson ref "$ref" '.plan.keeps_timetable and (.plan.fuel_l - $ref | fabs) < 1e-9
       and ([.plan.sections[].fuel_l] | add - $ref | fabs) < 1e-9 and (.plan.sections | length) == 3' \
    "$T/report.json" >/dev/null || fail "plan per section does not add up to the plan reference $ref"
# every finished run: three sections whose fuel adds up to its stored fuel, delays and stop
# errors as the timing table has them
for id in $(q "SELECT id FROM runs WHERE line_id='demo' AND status='finished'"); do
    fuel=$(q "SELECT fuel_l FROM runs WHERE id='$id'")
    jq -e --arg id "$id" --argjson f "$fuel" '[.drivers[].runs[] | select(.id == $id)][0] as $r
        | ($r.sections | length) == 3 and ([$r.sections[].fuel_l] | add - $f | fabs) < 1e-9
          and all($r.sections[]; .fuel_l > 0 and .plan_fuel_l > 0 and .time_s > 0)' "$T/report.json" >/dev/null \
        || fail "run $id: sections do not add up to $fuel l"
    for idx in 1 2 3; do
        want=$(q "SELECT printf('%.6f %.3f', delay_s, stop_error_m) FROM timing WHERE run_id='$id' AND idx=$idx")
        got=$(jq -r --arg id "$id" --argjson k $((idx - 1)) '[.drivers[].runs[] | select(.id == $id)][0].sections[$k]
              | "\(.delay_s * 1000000 | round / 1000000) \(.stop_error_m)"' "$T/report.json")
        awk -v a="$want" -v b="$got" 'BEGIN { split(a, x); split(b, y); exit !((x[1] - y[1])^2 < 1e-10 && (x[2] - y[2])^2 < 1e-6) }' \
            || fail "run $id point $idx: delay/stop error $got, the timing table $want"
    done
done
# the run that never moved: no section reached, no fuel there
jq -e '[.drivers[] | select(.driver == "Zero") | .runs[0].sections[]] | length == 3 and all(.reached == false and .fuel_l == null)' \
    "$T/report.json" >/dev/null || fail "Zero's sections"
# a run whose trace is gone: '—', its delays still shown
gone=$(q "SELECT id FROM runs WHERE driver='李明' AND options LIKE '%\"dx_km\":0.05,%'")
q "UPDATE runs SET trace = NULL WHERE id = '$gone'"
expect_rc 0 "$E" scores report --line demo --db "$DB" --json
jq -e --arg id "$gone" '[.drivers[].runs[] | select(.id == $id)][0].sections | all(.fuel_l == null and .time_s == null and .delay_s != null)' \
    "$T/out" >/dev/null || fail "a run without a trace has fuel or time per section"
expect_rc 0 "$E" scores report --line demo --db "$DB"
cp "$T/out" "$T/report.txt"
has "Los Tejares del Monte"
has "vs plan"
has "plan           "
grep -A4 "${gone%"${gone#????????}"}" "$T/report.txt" | grep -q 'Peñarroble.*—.*—' || fail "no '—' for the run without a trace"
has "runs 3 (finished 3)"
# tables by display width: every sections row of a reached point is as wide as its header
LC_ALL=C.UTF-8 awk '/^        to /{h=1; next} h && /^        [^ ]/ && !/not reached/ {print} !/^        /{h=0}' "$T/report.txt" >"$T/rows"
[ -s "$T/rows" ] || fail "no section rows"
widths=$(while IFS= read -r l; do printf '%s\n' "$l" | LC_ALL=C.UTF-8 wc -L; done <"$T/rows" | sort -u | wc -l)
[ "$widths" = 1 ] || fail "section rows of $widths display widths"
grep -q '^李明$' "$T/report.txt" || fail "driver heading"
# CSV is kept
expect_rc 0 "$E" scores report --line demo --db "$DB" --csv
[ "$(grep -vc '^#' "$T/out")" = 7 ] || fail "report --csv: header + 6 runs"

# --- filters, against sqlite3's own counts
cnt() { q "SELECT count(*) FROM runs WHERE $1"; }
expect_rc 0 "$E" scores report --line demo --since 2026-03-08 --until 2026-03-20 --db "$DB" --json
[ "$(jq '.statistics.runs' "$T/out")" = "$(cnt "line_id='demo' AND date >= '2026-03-08' AND date < '2026-03-21'")" ] \
    || fail "report --since --until: $(jq '.statistics.runs' "$T/out")"
jq -e '.filters.since == "2026-03-08T00:00:00.000" and .filters.until == "2026-03-21T00:00:00.000"' "$T/out" >/dev/null \
    || fail "report filters echoed"
expect_rc 0 "$E" scores report --line demo --driver Ana --db "$DB" --json
jq -e '[.drivers[].driver] == ["Ana"] and .statistics.runs == 3' "$T/out" >/dev/null || fail "report --driver"
expect_rc 0 "$E" scores history --driver Ana --since 2026-03-08T08:00 --db "$DB" --json
[ "$(jq '.runs | length' "$T/out")" = "$(cnt "driver='Ana' AND date >= '2026-03-08T08:00'")" ] || fail "history --since"
expect_rc 0 "$E" scores history --driver Ana --until 2026-03-08T07:59 --db "$DB"
has "History of Ana — 1 run (until 2026-03-08T07:59)"
expect_rc 0 "$E" scores export --since 2026-03-20 --db "$DB"
[ "$(jq '.runs | length' "$T/out")" = "$(cnt "date >= '2026-03-20'")" ] || fail "export --since"
expect_rc 0 "$E" scores export --line test-flat --db "$DB"
[ "$(jq '.runs | length' "$T/out")" = 1 ] || fail "export --line test-flat"
expect_rc 0 "$E" scores export --driver Ana --until 2026-03-31 --csv --db "$DB"
[ "$(grep -vc '^#' "$T/out")" = 4 ] || fail "export --driver --until --csv: header + 3"
expect_rc 0 "$E" scores history --driver Ana --since 2026-03-02T09:00+01:00 --db "$DB" --json
[ "$(jq '.runs | length' "$T/out")" = "$(cnt "driver='Ana' AND date >= '2026-03-02T08:00'")" ] || fail "an offset"
for bad in 2026-02-30 2026-03-01T24:00 yesterday 2026-3-1; do
    expect_rc 2 "$E" scores report --line demo --since "$bad" --db "$DB"
    grep -q "^ecodrive scores report: --since '$bad'" "$T/err" || fail "--since $bad: $(cat "$T/err")"
done
expect_rc 2 "$E" scores history --driver Ana --since 2026-03-10 --until 2026-03-09 --db "$DB"
grep -q 'is not before --until' "$T/err" || fail "an empty range: $(cat "$T/err")"
expect_rc 2 "$E" scores show "$gone" --since 2026-03-01 --db "$DB"

# --- the trend over dates: least squares in points per week, here against awk
expect_rc 0 "$E" scores history --driver Ana --line demo --db "$DB" --json
got=$(jq '.trend.points_per_week' "$T/out")
want=$(q "SELECT (julianday(date) - julianday('2026-03-01')) / 7, score FROM runs WHERE driver='Ana' AND line_id='demo' AND status='finished'" \
    | awk -F'|' '{ x[NR] = $1; y[NR] = $2; mx += $1; my += $2 } END { mx /= NR; my /= NR;
        for (i = 1; i <= NR; i++) { sxy += (x[i] - mx) * (y[i] - my); sxx += (x[i] - mx)^2 } printf "%.9f", sxy / sxx }')
awk -v a="$got" -v b="$want" 'BEGIN { exit !((a - b)^2 < 1e-12) }' || fail "trend $got points per week, least squares gives $want"
jq -e '.trend.runs == 3 and .trend.span_days == 14 and .trend.status == "ok"' "$T/out" >/dev/null || fail "trend: $(jq -c .trend "$T/out")"
lt 0 "$got" || fail "Ana improves (flatout, coast 0.95, coast): trend $got"
echo "# trend of Ana on demo: $got points per week (awk: $want)"
expect_rc 0 "$E" scores history --driver Ana --line demo --db "$DB"
has "points per week over 3 runs in 14.0 days (least squares)"
expect_rc 0 "$E" scores history --driver "李明" --db "$DB"
# (issue 27) 李明's two runs are at --dx 0.1 and --dx 0.05: two groups, one run each, no trend across
has "trend          — (1 finished run with a date: needs 3), group g1"
has "  g2   demo (238b9336), stock 592, policy 0fe00669, options {\"dx_km\":0.05,"
expect_rc 0 "$E" scores report --line demo --db "$DB"
has "  trend $(printf '%+.2f' "$got") points per week over 3 runs in 14.0 days (least squares)"

# --- diff
a1=$(echo $ana | cut -d' ' -f1)
a2=$(echo $ana | cut -d' ' -f2)
expect_rc 0 "$E" scores diff "$a1" "$a2" --db "$DB" --json
d1=$(q "SELECT fuel_l FROM runs WHERE id='$a1'")
d2=$(q "SELECT fuel_l FROM runs WHERE id='$a2'")
jq -e --argjson d "$(awk -v a="$d1" -v b="$d2" 'BEGIN { printf "%.17g", b - a }')" '(.fuel_l_diff - $d | fabs) < 1e-9 and (.sections | length) == 3 and .same_options and .same_policy
      and (([.sections[].fuel_l_diff] | add) - $d | fabs) < 1e-9 and (.notes | length) == 0' "$T/out" >/dev/null \
    || fail "diff --json: $(head -c 400 "$T/out")"
expect_rc 0 "$E" scores diff "$a1" "$a2" --db "$DB"
has "Peñarroble"
has "whole run"
l1=$(q "SELECT id FROM runs WHERE driver='李明' AND options LIKE '%\"dx_km\":0.1,%'")
expect_rc 0 "$E" scores diff "$a1" "$l1" --db "$DB"
grep -q '^note' "$T/out" && fail "runs judged alike given a note"
expect_rc 0 "$E" scores diff "$l1" "$gone" --db "$DB"
has "judged under different options"
flat=$(q "SELECT id FROM runs WHERE line_id='test-flat'")
expect_rc 2 "$E" scores diff "$a1" "$flat" --db "$DB"
grep -q 'are on different line content' "$T/err" || fail "diff across lines: $(cat "$T/err")"
[ ! -s "$T/out" ] || fail "diff across lines printed a table"
expect_rc 2 "$E" scores diff "$a1" --db "$DB"

# --- named classes of trainees (issue 27): scores class add/list/remove, --class on leaderboard,
#     report (its class trend the mean of its drivers' own), history and coach; Bo is not in the class
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Bo --db "$DB"
h_before=$("$E" scores hash --db "$DB")
expect_rc 2 "$E" scores class add Morning --db "$DB"
expect_rc 0 "$E" scores class add Morning Ana "李明" "Nobody" --db "$DB"
has "class Morning: 3 drivers added, 0 already in it"
has "note: Nobody has no run in this store yet"
expect_rc 0 "$E" scores class remove Morning Nobody --db "$DB"
expect_rc 1 "$E" scores class remove Morning Nobody --db "$DB"
expect_rc 0 "$E" scores class list --db "$DB"
has "Morning (2 drivers)"
grep -Eq "^  Ana +4 runs$" "$T/out" || fail "class list: Ana's 4 runs: $(cat "$T/out")"
grep -Eq "^  李明 +2 runs$" "$T/out" || fail "class list: 李明's 2 runs"
[ "$("$E" scores hash --db "$DB")" = "$h_before" ] || fail "a class changed the store's content hash"
# a class remove whose COMMIT fails (a file-size limit the write-ahead log outgrows: 3000
# members, 64 blocks of dash's 512 bytes): exit 1 with the store's error, the class as it was,
# and a remove after it works (it finalized its statement a second time before: a crash or a hang)
CL="$T/classes.db"
for k in 0 1 2 3 4 5 6 7 8 9 10 11; do
    "$E" scores class add Big $(seq -f "a-trainee-with-a-long-name-$k-%06g" 1 250) --db "$CL" >/dev/null 2>&1
done
expect_rc 1 timeout 60 dash -c 'trap "" XFSZ; ulimit -f 64; exec "$@"' sh "$E" scores class remove Big --db "$CL"
grep -q "classes.db: removing from the class: disk I/O error" "$T/err" || fail "failed remove: $(cat "$T/err")"
expect_rc 0 "$E" scores class list Big --db "$CL"
has "Big (3000 drivers)"
expect_rc 0 "$E" scores class remove Big --db "$CL"
has "class Big: 3000 drivers removed"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --json
jq -e '[.entries[].driver] | index("Bo") != null' "$T/out" >/dev/null || fail "Bo not on the whole leaderboard"
expect_rc 0 "$E" scores leaderboard --line demo --class Morning --db "$DB" --json
jq -e '.class == "Morning" and .class_drivers == 2 and ([.entries[].driver] | sort) == ["Ana", "李明"]
       and ([.entries[].rank] == [1, 2])' "$T/out" >/dev/null || fail "leaderboard --class: $(head -c 300 "$T/out")"
expect_rc 0 "$E" scores leaderboard --line demo --class Morning --db "$DB"
has "class          Morning: 2 of its 2 drivers ranked here"
expect_rc 1 "$E" scores leaderboard --line demo --class Evening --db "$DB"
grep -q "no class 'Evening' in this store" "$T/err" || fail "unknown class: $(cat "$T/err")"
expect_rc 2 "$E" scores report --line demo --class Morning --driver Ana --db "$DB"
expect_rc 0 "$E" scores report --line demo --class Morning --db "$DB" --json
ncl=$(q "SELECT count(*) FROM runs WHERE line_id='demo' AND driver IN ('Ana', '李明')")
jq -e --argjson n "$ncl" '.filters.class == "Morning" and ([.drivers[].driver] == ["Ana", "李明"])
       and ([.drivers[].runs | length] | add) == $n and .statistics.drivers == 2' "$T/out" >/dev/null \
    || fail "report --class --json: $(head -c 300 "$T/out")"
ppw=$(jq '.statistics.trend.points_per_week' "$T/out")
expect_rc 0 "$E" scores report --line demo --driver Ana --db "$DB" --json
[ "$(jq '.drivers[0].statistics.trend.points_per_week' "$T/out")" = "$ppw" ] \
    || fail "the class trend is not Ana's own (the only driver of Morning with a trend): $ppw"
expect_rc 0 "$E" scores report --line demo --class Morning --db "$DB"
has "Class Morning (2 of its 2 drivers drove here)"
expect_rc 0 "$E" scores report --line demo --class Morning --db "$DB" --csv
[ "$(($(grep -vc "^#" "$T/out") - 1))" = "$ncl" ] || fail "report --class --csv: $(wc -l <"$T/out") lines, $ncl runs"
grep -q '^Bo,' "$T/out" && fail "report --class --csv lists Bo"
expect_rc 0 "$E" scores history --class Morning --db "$DB" --json
jq -e '.class == "Morning" and ([.histories[].driver] == ["Ana", "李明"])' "$T/out" >/dev/null \
    || fail "history --class --json: $(head -c 300 "$T/out")"
expect_rc 0 "$E" coach --class Morning --db "$DB" --json --jobs 2
jq -e '.summary.drivers == 2 and ([.drivers[].driver] == ["Ana", "李明"])
       and (.summary.most_common_costly_habit == null or (.summary.first_for_drivers >= 1))' "$T/out" >/dev/null \
    || fail "coach --class --json: $(head -c 300 "$T/out")"
top=$(jq -r '[.drivers[] | select(.habits | length > 0) | .habits[0].habit] | group_by(.) | max_by(length) | .[0]' "$T/out")
[ "$(jq -r '.summary.most_common_costly_habit' "$T/out")" = "$top" ] || fail "coach --class: the most common first habit is $top"
# a renamed driver keeps the class; a store with classes is still imported (they are not copied)
expect_rc 0 "$E" scores rename-driver "李明" "Li Ming" --new-driver --db "$DB"
expect_rc 0 "$E" scores class list Morning --db "$DB"
has "Li Ming"
expect_rc 0 "$E" run --line demo --driver-model coast --driver Cid --db "$T/lap.db"
expect_rc 0 "$E" scores class add Laptop Cid --db "$T/lap.db"
expect_rc 0 "$E" scores import "$T/lap.db" --db "$T/trainer.db"
expect_rc 0 "$E" scores class list --db "$T/trainer.db"
has "no classes"
# a driver renamed onto one of the same class (a merge): the class keeps one of them
expect_rc 0 "$E" run --line demo --driver-model flatout --driver Dee --db "$T/lap.db"
expect_rc 0 "$E" scores class add Laptop Dee --db "$T/lap.db"
expect_rc 0 "$E" scores rename-driver Cid Dee --db "$T/lap.db"
expect_rc 0 "$E" scores class list Laptop --db "$T/lap.db"
has "Laptop (1 driver"
grep -Eq "^  Dee +2 runs$" "$T/out" || fail "class after a merge: $(cat "$T/out")"

# --- a printable report per driver (PDF) and the desk as one HTML page (issue 27); numbers traced to
#     the runs: the PDF's text is the text report's, the HTML's cells are the leaderboard's and the runs'
expect_rc 0 "$E" scores report --line demo --driver Ana --db "$DB"
cp "$T/out" "$T/ana.txt"
expect_rc 0 "$E" scores report --line demo --driver Ana --pdf "$T/ana.pdf" --db "$DB"
has "wrote $T/ana.pdf (2 pages: the report of Ana on demo"
[ "$(head -c 5 "$T/ana.pdf")" = "%PDF-" ] || fail "report --pdf: not a PDF"
[ "$(pdfinfo "$T/ana.pdf" | sed -n 's/^Pages: *//p')" = 2 ] || fail "report --pdf: $(pdfinfo "$T/ana.pdf" | grep Pages)"
pdftotext -raw "$T/ana.pdf" "$T/ana.pdf.txt"
for id in $(q "SELECT substr(id, 1, 8) FROM runs WHERE driver='Ana' AND line_id='demo'"); do
    grep -q "$id" "$T/ana.pdf.txt" || fail "report --pdf lacks Ana's run $id"
done
stats=$(grep '^  runs ' "$T/ana.txt" | tr -s ' ' | sed 's/^ //')
tr -s ' ' <"$T/ana.pdf.txt" | sed 's/^ //' | grep -qxF -- "$stats" || fail "report --pdf: the statistics '$stats' not in the PDF"
grep -q "Ana: 3 runs" "$T/ana.pdf.txt" || fail "report --pdf: no plot page of Ana's 3 runs"
expect_rc 2 "$E" scores report --line demo --pdf "$T/x.pdf" --db "$DB"
expect_rc 2 "$E" scores report --line demo --driver Ana --out "$T/x.png" --db "$DB"
[ ! -e "$T/x.pdf" ] && [ ! -e "$T/x.png" ] || fail "a refused --pdf wrote a file"
expect_rc 0 "$E" scores desk --html "$T/desk.html" --db "$DB"
xmllint --noout "$T/desk.html" 2>"$T/xml" || fail "desk --html is not well-formed: $(head -c 300 "$T/xml")"
grep -Eq '<script|<link|<img|(src|href)="(https?:)?//' "$T/desk.html" && fail "desk --html fetches something"
x() { xmllint --xpath "$1" "$T/desk.html"; }
[ "$(x "count(//*[local-name()='table' and @class='leaderboard'])")" = 2 ] || fail "desk --html: a leaderboard per line"
[ "$(x "count(//*[local-name()='table' and @class='history'])")" = "$(q 'SELECT count(DISTINCT driver) FROM runs')" ] \
    || fail "desk --html: a history table per driver"
[ "$(x "count(//*[local-name()='div' and @class='plot']/*[local-name()='svg'])")" = "$(q 'SELECT count(DISTINCT driver) FROM runs')" ] \
    || fail "desk --html: an inline SVG plot per driver"
expect_rc 0 "$E" scores leaderboard --line demo --db "$DB" --json
cell() { x "string((//*[local-name()='section' and @id='line-1']//*[local-name()='tbody']/*[local-name()='tr'])[$1]/*[local-name()='td'][$2])"; }
[ "$(cell 1 2)" = "$(jq -r '.entries[0].driver' "$T/out")" ] || fail "desk --html: demo's first driver $(cell 1 2)"
[ "$(cell 1 3)" = "$(jq -r '.entries[0].score | .*10 | round / 10 | tostring' "$T/out" | awk '{ printf "%.1f", $1 }')" ] \
    || fail "desk --html: demo's best score $(cell 1 3)"
nana=$(q "SELECT count(*) FROM runs WHERE driver='Ana'")
[ "$(x "count(//*[local-name()='section' and *[local-name()='h2']='Ana']//*[local-name()='tbody']/*[local-name()='tr'])")" = "$nana" ] \
    || fail "desk --html: Ana's $nana runs"
# --- issue 27 finding 11: report and show agree on a stopped-short run's first section (not
# reached: no time, fuel or comparison with the plan's whole section; before, report said
# 0:06:17, 3.70 l, -47.9 % against the plan where show said not reached); report says what was
# driven in it; and show prints the policy's values as plain numbers (base 100, not 1e+02)
SDB="$T/short.db"
printf 'km,notch\n0,6\n0.5,0\n' >"$T/short.csv"
expect_rc 0 "$E" run --line demo --script "$T/short.csv" --driver Short --db "$SDB" --json
[ "$(jq -r .status "$T/out")" = stopped_short ] || fail "the short script does not stop short: $(jq -r .status "$T/out")"
sid=$(jq -r .run_id "$T/out")
expect_rc 0 "$E" scores show "$sid" --db "$SDB"
grep -q "^  Villanueva de Prácticas - Los Tejares del Monte  *— .* — .*(not reached)$" "$T/out" \
    || fail "show: the first section of a stopped-short run: $(grep 'Tejares' "$T/out")"
grep -q '"base":100}' "$T/out" || fail "show: the policy's values are not plain numbers: $(grep 'policy values' "$T/out")"
grep -q 'e+0' "$T/out" && fail "show prints a number as 1e+0…: $(grep 'e+0' "$T/out")"
expect_rc 0 "$E" scores report --line demo --db "$SDB"
grep -q "^        Los Tejares del Monte  *6.5  *—  *—  *—  *—  *7.10  *—  .*(not reached: 0:0[0-9]:[0-9][0-9], [0-9.]* l driven in it)$" "$T/out" \
    || fail "report: the first section of a stopped-short run: $(grep 'Tejares' "$T/out")"
expect_rc 0 "$E" scores report --line demo --db "$SDB" --json
jq -e '.drivers[0].runs[0].sections[0] | .reached == false and .time_s == null and .fuel_l == null
       and .fuel_vs_plan_pct == null and .driven_fuel_l > 0 and .driven_time_s > 0' "$T/out" >/dev/null \
    || fail "report --json: $(jq -c '.drivers[0].runs[0].sections[0]' "$T/out")"

[ "$fails" = 0 ] || { echo "scores_desk.sh: $fails failure(s)" >&2; exit 1; }
echo "scores_desk.sh: ok"
