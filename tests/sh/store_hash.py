#!/usr/bin/env python3
"""store_hash.py DB: `ecodrive scores hash` of an SQLite score store, computed from the
definition in docs/store.md ("Content hash") alone, with Python's sqlite3 and the xxhsum
program (Debian's xxhash) -- none of ecodrive's code -- so a test can hold the two
against each other (tests/scores_depot_rel.sh)."""
import sqlite3
import subprocess
import sys

# each table's columns in the order docs/store.md's table lists them
PARTS = ["fuel_bonus", "fuel_penalty", "late_penalty", "early_penalty", "overspeed_penalty",
         "braking_penalty", "stop_penalty", "missed_penalty", "unreached_penalty"]
RUNS = ["id", "driver", "line_id", "line_hash", "stock_id", "stock_hash", "date", "mode", "status",
        "time_s", "distance_km", "fuel_l", "fuel_l_per_km", "co2_kg", "cost", "delay_s", "on_time",
        "overspeed_events", "decel_events", "late_events", "missed_stops", "overspeed_kmh_km",
        "score", "ref_kind", "ref_fuel_l", "policy_hash"] + PARTS + [
        "n_timing", "n_events", "trace_format", "trace",
        "options", "policy", "unfinished_penalty", "checksum", "options_hash"]
TIMING = ["run_id", "idx", "station", "km", "stop", "scheduled_s", "actual_s", "delay_s",
          "stopped", "stop_error_m"]
EVENTS = ["run_id", "seq", "kind", "station", "km", "time_s", "value", "value2"]
JUDGEMENTS = ["run_id", "seq", "date", "policy_hash", "policy", "score", "on_time"] + PARTS + [
              "unfinished_penalty"]
ADVICE = ["run_id", "format", "shown"]
# (table, columns, key, order, only when the part has rows)
TABLES = [("runs", RUNS, "id", "id", False),
          ("timing", TIMING, "run_id", "run_id, idx", False),
          ("events", EVENTS, "run_id", "run_id, seq", False),
          ("judgements", JUDGEMENTS, "run_id", "run_id, seq", True),
          ("advice", ADVICE, "run_id", "run_id", True)]
BOUNDS = list("123456789abcdef")


def xxh3(data):
    out = subprocess.run(["xxhsum", "-H3", "-"], input=data, capture_output=True, check=True)
    return out.stdout.decode().rsplit("=", 1)[1].strip()


def value(kind, v):
    kind = kind.decode()
    if kind == "null":
        return b"N;"
    if kind == "integer":
        return b"I%d;" % v
    if kind == "real":
        return b"F" + ("%.17g" % v).encode() + b";"
    data = v if isinstance(v, bytes) else str(v).encode()
    return (b"T" if kind == "text" else b"B") + b"%d:" % len(data) + data + b";"


def part_dump(con, p):
    lo = BOUNDS[p - 1] if p > 0 else None
    hi = BOUNDS[p] if p < len(BOUNDS) else None
    out = []
    for table, cols, key, order, lazy in TABLES:
        if lo and hi:
            where, args = "%s >= ? AND %s < ?" % (key, key), (lo, hi)
        elif hi:
            where, args = "%s < ? OR %s IS NULL" % (key, key), (hi,)
        else:
            where, args = "%s >= ?" % key, (lo,)
        sel = ", ".join("typeof(%s), %s" % (c, c) for c in cols)
        rows = con.execute("SELECT %s FROM %s WHERE %s ORDER BY %s" % (sel, table, where, order), args).fetchall()
        if lazy and not rows:
            continue
        out.append(b"table " + table.encode() + b"\n")
        for row in rows:
            out.append(b"".join(value(row[i], row[i + 1]) for i in range(0, len(row), 2)) + b"\n")
    return b"".join(out)


def main():
    con = sqlite3.connect("file:%s?mode=ro" % sys.argv[1], uri=True)
    con.text_factory = bytes
    version = con.execute("PRAGMA user_version").fetchone()[0]
    text = b"ecodrive-store user_version=%d\n" % version
    for p in range(16):
        text += xxh3(part_dump(con, p)).encode() + b"\n"
    print(xxh3(text))


main()
