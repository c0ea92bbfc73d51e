#!/bin/sh
# The model against itself (issue 24, finding 7), on every shipped line with the coast and
# flatout drivers:
#   identity: `run --log` at 1 s and at 20 s, compared with the run's options (--dx and --nx of
#             its `options`), gives speed RMSE <= 0.05 km/h and fuel error <= 0.1 %; the 20 s
#             log is a sparse log, not a log of gaps, and raises no data warning;
#   replay:   the run's trace turned into a script (km,notch) and run again makes the same stops,
#             time within 1 s, fuel within 0.1 %.
# Before the fix: the 1 s log compared at 0.1-1.2 km/h, the 20 s log had "no motion", and the
# replayed flatout trace ran through 4 of 8 stops on valencia-cuenca (8601 -> 8327 s).
. tests/sh/lib.sh
export ECODRIVE_DB="$T/scores.db"
bad_cases=0

# the options: an interval out of range or without --log is a bad argument (exit 2); a log that
# cannot be written is bad data (exit 1) and nothing is left behind
n=$((n + 1))
expect_rc 2 $E run --line demo --stock 592 --driver-model coast --log "$T/z.csv" --log-every 0
expect_rc 2 $E run --line demo --stock 592 --driver-model coast --log-every 5
expect_rc 1 $E run --line demo --stock 592 --driver-model coast --log "$T/no/such/dir/z.csv"
[ ! -e "$T/z.csv" ] && [ ! -e "$T/no" ] || fail "a refused --log left a file"
grep -q "cannot write the log" "$T/err" || fail "no reason for the log not written: $(cat "$T/err")"
$E run --help | grep -q -- "--log-every S" || fail "run --help has no --log-every"
[ "$fails" -eq 0 ] || bad_cases=1

for dir in lines/*/; do
    L=$(basename "$dir")
    for M in coast flatout; do
        n=$((n + 1))
        fails0=$fails
        if ! $E run --line "$L" --stock 592 --driver-model "$M" --trace "$T/t.csv" --json >"$T/a.json" 2>"$T/err"; then
            fail "$L $M: run: $(head -c 300 "$T/err")"
            continue
        fi
        rm -f "$T/l1.csv" "$T/l20.csv"
        $E run --line "$L" --stock 592 --driver-model "$M" --log "$T/l1.csv" >/dev/null 2>"$T/err" \
            || fail "$L $M: run --log: $(head -c 300 "$T/err")"
        $E run --line "$L" --stock 592 --driver-model "$M" --log "$T/l20.csv" --log-every 20 >/dev/null 2>&1 \
            || fail "$L $M: run --log-every 20"
        { echo "km,notch"; awk -F, '/^#/ { next } h++ { print $1 "," $4 }' "$T/t.csv"; } >"$T/s.csv"
        $E run --line "$L" --stock 592 --script "$T/s.csv" --trace "$T/t2.csv" --json >"$T/b.json" 2>"$T/err" \
            || fail "$L $M: the trace replayed as a script: $(head -c 300 "$T/err")"
        # the run's model options: its step and mass points
        O=$(python3 -c "import json; o = json.load(open('$T/a.json'))['options']; print('--dx %g --nx %d' % (o['dx_km'], o['nx']))")
        $E compare "$T/l1.csv" --line "$L" --stock 592 $O --json >"$T/c1.json" 2>"$T/err" \
            || fail "$L $M: compare the 1 s log: $(head -c 300 "$T/err")"
        $E compare "$T/l20.csv" --line "$L" --stock 592 $O --json >"$T/c20.json" 2>"$T/err20" \
            || fail "$L $M: compare the 20 s log: $(head -c 300 "$T/err20")"
        ! grep -q "gap" "$T/err20" || fail "$L $M: the 20 s log read as gaps: $(head -c 300 "$T/err20")"
        # the data checks on the clean 20 s log (a line too short for diagnose's windows says so)
        echo '{}' >"$T/d20.json"
        $E diagnose "$T/l20.csv" --line "$L" --stock 592 $O --json >"$T/d20.json" 2>"$T/errd" \
            || grep -q "too little motion to diagnose" "$T/errd" || fail "$L $M: diagnose the 20 s log: $(head -c 300 "$T/errd")"
        python3 - "$L" "$M" "$T" <<'EOF' || fail "$L $M"
import csv, json, sys
L, M, T = sys.argv[1:4]
a, b = json.load(open(T + '/a.json')), json.load(open(T + '/b.json'))
def load(fn):
    try:
        return json.load(open(fn))
    except (OSError, ValueError):
        return None
c1, c20, d20 = load(T + '/c1.json'), load(T + '/c20.json'), load(T + '/d20.json') or {}
def stops(fn):
    return [r['km'] for r in csv.DictReader(l for l in open(fn) if not l.startswith('#')) if r['stop_min']]
bad = []
# the log: SPEC columns, the line and stock named, 1 s rows, the last at the terminus
import os
have_log = os.path.exists(T + '/l1.csv') and c1 and c20 and 'speed_rmse_kmh' in c1 and 'speed_rmse_kmh' in c20
if not have_log:
    bad.append('no log of the run to compare')
rows = [] if not have_log else list(csv.DictReader(l for l in open(T + '/l1.csv') if not l.startswith('#')))
if have_log:
    head = open(T + '/l1.csv').read()
    if '# line = %s\n' % L not in head or '# stock = 592\n' not in head:
        bad.append('the log does not name its line and stock')
    if list(rows[0].keys()) != ['time_s', 'km', 'speed_kmh', 'notch', 'fuel_l']:
        bad.append('log columns %s' % list(rows[0].keys()))
    last = rows[-1]
    if abs(float(last['time_s']) - a['time_s']) > 1e-3 or abs(float(last['fuel_l']) - a['fuel_l']) > 1e-5 \
            or abs(float(last['km']) - a['distance_km']) > 1e-5:
        bad.append('last log row %s, the run ended at %.3f s, %.4f km, %.5f l' % (last, a['time_s'], a['distance_km'], a['fuel_l']))
    # a row every second, and rows where the notch changes
    times = [float(r['time_s']) for r in rows]
    secs = set(round(t) for t in times if abs(t - round(t)) < 1e-6)
    if any(k not in secs for k in range(int(a['time_s']) + 1)) or any(q <= p for p, q in zip(times, times[1:])):
        bad.append('log rows: not every second, or time not rising')
    if any(p['notch'] != q['notch'] and abs(float(q['time_s']) - round(float(q['time_s']))) < 1e-6
           and float(q['speed_kmh']) > 0 and abs(float(q['km']) * 10 - round(float(q['km']) * 10)) > 1e-4
           for p, q in zip(rows, rows[1:])):
        bad.append('a notch changes between grid points without a row where it changed')
    if stops(T + '/t.csv') and not any(float(r['speed_kmh']) == 0 and 0 < float(r['time_s']) < a['time_s'] for r in rows):
        bad.append('no dwell rows at speed 0')
    # identity: speed RMSE <= 0.05 km/h, fuel within 0.1 %
    for name, c in (('1 s', c1), ('20 s', c20)):
        r, f = c.get('speed_rmse_kmh'), c.get('fuel_error_pct')
        if r is None or not r <= 0.05:
            bad.append('%s log: speed RMSE %s km/h, not <= 0.05' % (name, r))
        if f is None or not abs(f) <= 0.1:
            bad.append('%s log: fuel error %s %%, beyond 0.1 %%' % (name, f))
    if d20.get('data_warnings'):
        bad.append('data warnings on the clean 20 s log: %s' % d20['data_warnings'])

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
        [ "$fails" -eq "$fails0" ] || bad_cases=$((bad_cases + 1))
    done
done
echo "wb_identity_rel: $((n - bad_cases)) passed, $bad_cases failed"
[ "$fails" -eq 0 ]
