#!/bin/sh
# The model against itself (issue 24, finding 7), on every shipped line with the coast and
# flatout drivers:
#   identity: `run --log` (1 s) compared with the same options (--dx 0.1, the run's step) gives
#             speed RMSE <= 0.05 km/h and fuel error <= 0.1 %;
#   replay:   the run's trace turned into a script (km,notch) and run again makes the same stops,
#             time within 1 s, fuel within 0.1 %;
#   and a 20 s log of the run is a sparse log, not a log of gaps: compare reads it whole.
# Before the fix: the 1 s log compared at 0.1-1.2 km/h, the 20 s log had "no motion", and the
# replayed flatout trace ran through 4 of 8 stops on valencia-cuenca (8601 -> 8327 s).
. tests/sh/lib.sh
export ECODRIVE_DB="$T/scores.db"

for dir in lines/*/; do
    L=$(basename "$dir")
    for M in coast flatout; do
        n=$((n + 1))
        if ! $E run --line "$L" --stock 592 --driver-model "$M" --trace "$T/t.csv" --log "$T/l1.csv" --json \
            >"$T/a.json" 2>"$T/err"; then
            fail "$L $M: run --log: $(head -c 300 "$T/err")"
            continue
        fi
        $E run --line "$L" --stock 592 --driver-model "$M" --log "$T/l20.csv" --log-every 20 >/dev/null 2>&1 \
            || fail "$L $M: run --log-every 20"
        { echo "km,notch"; awk -F, 'NR > 1 { print $1 "," $4 }' "$T/t.csv"; } >"$T/s.csv"
        $E run --line "$L" --stock 592 --script "$T/s.csv" --trace "$T/t2.csv" --json >"$T/b.json" 2>"$T/err" \
            || fail "$L $M: the trace replayed as a script: $(head -c 300 "$T/err")"
        $E compare "$T/l1.csv" --line "$L" --stock 592 --dx 0.1 --json >"$T/c1.json" 2>"$T/err" \
            || fail "$L $M: compare the 1 s log: $(head -c 300 "$T/err")"
        $E compare "$T/l20.csv" --line "$L" --stock 592 --dx 0.1 --json >"$T/c20.json" 2>"$T/err20" \
            || fail "$L $M: compare the 20 s log: $(head -c 300 "$T/err20")"
        ! grep -q "gap" "$T/err20" || fail "$L $M: the 20 s log read as gaps: $(head -c 300 "$T/err20")"
        python3 - "$L" "$M" "$T" <<'EOF' || fail "$L $M"
import csv, json, sys
L, M, T = sys.argv[1:4]
a, b = json.load(open(T + '/a.json')), json.load(open(T + '/b.json'))
c1 = json.load(open(T + '/c1.json'))
def stops(fn):
    return [r['km'] for r in csv.DictReader(open(fn)) if r['stop_min']]
bad = []
# the log: SPEC columns, the line and stock named, 1 s rows, the last at the terminus
rows = list(csv.DictReader(l for l in open(T + '/l1.csv') if not l.startswith('#')))
head = open(T + '/l1.csv').read()
if '# line = %s\n' % L not in head or '# stock = 592\n' not in head:
    bad.append('the log does not name its line and stock')
if list(rows[0].keys()) != ['time_s', 'km', 'speed_kmh', 'notch', 'fuel_l']:
    bad.append('log columns %s' % list(rows[0].keys()))
last = rows[-1]
if abs(float(last['time_s']) - a['time_s']) > 1e-3 or abs(float(last['fuel_l']) - a['fuel_l']) > 1e-5 \
        or abs(float(last['km']) - a['distance_km']) > 1e-5:
    bad.append('last log row %s, the run ended at %.3f s, %.4f km, %.5f l' % (last, a['time_s'], a['distance_km'], a['fuel_l']))
steps = [float(q['time_s']) - float(p['time_s']) for p, q in zip(rows, rows[1:-1])]
if any(abs(s - 1) > 1e-6 for s in steps):
    bad.append('log rows are not 1 s apart')
if stops(T + '/t.csv') and not any(float(r['speed_kmh']) == 0 and 0 < float(r['time_s']) < a['time_s'] for r in rows):
    bad.append('no dwell rows at speed 0')
# identity
if not c1['speed_rmse_kmh'] <= 0.05:
    bad.append('1 s log: speed RMSE %.4f km/h > 0.05' % c1['speed_rmse_kmh'])
if not abs(c1['fuel_error_pct']) <= 0.1:
    bad.append('1 s log: fuel error %.4f %% beyond 0.1 %%' % c1['fuel_error_pct'])
# replay
if stops(T + '/t.csv') != stops(T + '/t2.csv'):
    bad.append('replay stops at %s, the run at %s' % (stops(T + '/t2.csv'), stops(T + '/t.csv')))
if not abs(b['time_s'] - a['time_s']) <= 1:
    bad.append('replay time %.1f s, the run %.1f s' % (b['time_s'], a['time_s']))
if not abs(b['fuel_l'] - a['fuel_l']) <= 0.001 * a['fuel_l']:
    bad.append('replay fuel %.3f l, the run %.3f l' % (b['fuel_l'], a['fuel_l']))
if b['status'] != 'finished':
    bad.append('replay ' + b['status'])
for x in bad:
    print('FAIL: %s %s: %s' % (L, M, x), file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
    done
done
echo "wb_identity: $((n - fails)) passed, $fails failed"
[ "$fails" -eq 0 ]
