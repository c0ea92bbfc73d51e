#!/usr/bin/env python3
"""Re-time a line's timetable from the engine: every section's scheduled running time is
the flatout driver's (the fastest the 592 can run it) times 1 + MARGIN, rounded up to
15 s; dwells are kept; fixed times (--keep NAME=hh:mm:ss) stay as published.
Usage: tools/retime.py lines/valencia-cuenca [--margin 0.07] [--keep Aldaia=08:04:00]"""
import csv, json, math, subprocess, sys

def hms(t):
    t = int(round(t)); return "%02d:%02d:%02d" % (t // 3600, t // 60 % 60, t % 60)
def secs(s):
    p = [int(x) for x in s.split(':')] + [0]; return p[0] * 3600 + p[1] * 60 + p[2]

line = sys.argv[1]; margin = 0.07; keep = {}
args = sys.argv[2:]
while args:
    a = args.pop(0)
    if a == '--margin': margin = float(args.pop(0))
    elif a == '--keep': k, v = args.pop(0).split('='); keep[k] = secs(v)
path = line + '/stations.csv'
head = [l for l in open(path, encoding='utf-8') if l.startswith('#')]
rows = list(csv.DictReader(l for l in open(path, encoding='utf-8') if not l.startswith('#')))
out = subprocess.run(['./build/rel/ecodrive', 'run', '--line', line, '--driver-model', 'flatout', '--json'],
                     capture_output=True, text=True, check=True).stdout
timing = json.loads(out)['timing']
t0 = secs(rows[0]['depart'])
prev_dep_sched, prev_dep_act = t0, 0.0
for r, tm in zip(rows[1:], timing):
    run = tm['time_s'] - prev_dep_act
    sched = prev_dep_sched + math.ceil(run * (1 + margin) / 15.0) * 15
    if r['name'] in keep: sched = keep[r['name']]
    if r['stop'] == 'yes' and r['arrive']:
        dwell = (secs(r['depart']) - secs(r['arrive'])) if r['depart'] else 0
        r['arrive'] = hms(sched)
        if r['depart']: r['depart'] = hms(sched + dwell)
        prev_dep_sched = sched + dwell
        prev_dep_act = tm['depart_time_s'] if tm.get('depart_time_s') is not None else tm['time_s']
    else:
        r['depart'] = hms(sched); prev_dep_sched = sched; prev_dep_act = tm['time_s']
with open(path, 'w', encoding='utf-8', newline='') as f:
    f.writelines(head)
    w = csv.DictWriter(f, fieldnames=['km', 'name', 'arrive', 'depart', 'stop'], lineterminator='\n')
    w.writeheader(); w.writerows(rows)
print(path, 'terminus', rows[-1]['arrive'])
