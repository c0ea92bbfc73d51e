#!/bin/sh
# bench/report_store.sh DB [COPIES] — the store `scores report` is measured on (README, "The
# trainer's desk"): two real runs on demo (coast and flatout, with their traces, timing points
# and events) recorded by ECODRIVE (default build/rel/ecodrive), then COPIES (default 5000)
# copies of each under new ids, 200 drivers and dates over 90 days: 2 × COPIES runs.  The
# copies keep the originals' checksums (`scores check` reports them; the report does not read
# them).  Then: /usr/bin/time -f '%e s %M KB' ecodrive scores report --line demo --db DB >/dev/null
set -eu
DB=$1
N=${2:-5000}
E=${ECODRIVE:-build/rel/ecodrive}
[ ! -e "$DB" ] || { echo "report_store.sh: $DB exists" >&2; exit 1; }
"$E" run --line demo --driver-model coast --driver seed --db "$DB" >/dev/null
"$E" run --line demo --driver-model flatout --driver seed --db "$DB" >/dev/null
cols="id, driver, line_id, line_hash, stock_id, stock_hash, date, mode, status, time_s, distance_km, fuel_l,
 fuel_l_per_km, co2_kg, cost, delay_s, on_time, overspeed_events, decel_events, late_events, missed_stops,
 overspeed_kmh_km, score, ref_kind, ref_fuel_l, policy_hash, fuel_bonus, fuel_penalty, late_penalty, early_penalty,
 overspeed_penalty, braking_penalty, stop_penalty, missed_penalty, unreached_penalty, n_timing, n_events,
 trace_format, trace, options, policy, unfinished_penalty, checksum, options_hash"
sqlite3 "$DB" "
CREATE TEMP TABLE src AS SELECT * FROM runs;
CREATE TEMP TABLE n(i INTEGER PRIMARY KEY);
WITH RECURSIVE c(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM c WHERE i < $N) INSERT INTO n SELECT i FROM c;
CREATE TEMP TABLE map AS SELECT lower(hex(randomblob(16))) AS nid, src.id AS oid, n.i AS i FROM src, n;
BEGIN;
INSERT INTO runs($cols) SELECT m.nid, printf('driver %03d', m.i % 200), line_id, line_hash, stock_id, stock_hash,
  strftime('%Y-%m-%dT%H:%M:%S.000Z', '2026-01-01', '+' || (m.i * 37 % 90) || ' days', '+' || (m.i % 86000) || ' seconds'),
  mode, status, time_s, distance_km, fuel_l, fuel_l_per_km, co2_kg, cost, delay_s, on_time, overspeed_events,
  decel_events, late_events, missed_stops, overspeed_kmh_km, score + (m.i % 17) - 8, ref_kind, ref_fuel_l,
  policy_hash, fuel_bonus, fuel_penalty, late_penalty, early_penalty, overspeed_penalty, braking_penalty,
  stop_penalty, missed_penalty, unreached_penalty, n_timing, n_events, trace_format, trace, options, policy,
  unfinished_penalty, checksum, options_hash
  FROM map m JOIN src ON src.id = m.oid;
INSERT INTO timing(run_id, idx, station, km, stop, scheduled_s, actual_s, delay_s, stopped, stop_error_m)
  SELECT m.nid, t.idx, t.station, t.km, t.stop, t.scheduled_s, t.actual_s, t.delay_s, t.stopped, t.stop_error_m
  FROM map m JOIN timing t ON t.run_id = m.oid;
INSERT INTO events(run_id, seq, kind, station, km, time_s, value, value2)
  SELECT m.nid, e.seq, e.kind, e.station, e.km, e.time_s, e.value, e.value2 FROM map m JOIN events e ON e.run_id = m.oid;
DELETE FROM timing WHERE run_id IN (SELECT id FROM runs WHERE driver = 'seed');
DELETE FROM events WHERE run_id IN (SELECT id FROM runs WHERE driver = 'seed');
DELETE FROM runs WHERE driver = 'seed';
COMMIT;
ANALYZE;"
echo "report_store.sh: $(sqlite3 "$DB" 'SELECT count(*) FROM runs') runs in $DB"
