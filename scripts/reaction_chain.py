#!/usr/bin/env python3
"""Reaction chain of the at-fault pedestrian contacts outside the stopping envelope (docs/execution.md, session 7)
in `bisnav sim run <scenario> --seed K --json --log run.jsonl` logs. Per contact, times in s after the pedestrian
appeared (the collision monitor's rule, as fresh_contacts.py):
  seen       the first scan with a return on him (beam within +-4 of his bearing, range within radius + 0.15 m)
  avoid_cut  the first tick whose avoided speed is below the command by > 0.02 or dropped by > 0.05 (0: already cut)
  cmd_brake  the first tick whose applied command fell by > 0.005 m/s
  decel07    the first tick whose TRUE tick-mean deceleration reached 0.7 m/s^2 (the drive saturates at 0.8)
and gap0 / v0 (distance to the footprint and car speed at the appearance), vc / close (car speed and closing speed
at the contact). --all: the contacts inside the envelope too.
Usage: scripts/reaction_chain.py run1.jsonl [run2.jsonl ...] [--all]"""
import bisect
import importlib.util
import json
import math
import os
import sys
spec = importlib.util.spec_from_file_location('fc', os.path.join(os.path.dirname(os.path.abspath(__file__)), 'fresh_contacts.py'))
fc = importlib.util.module_from_spec(spec); spec.loader.exec_module(fc)

def seen_in(sc, pose, p):
    q = fc.to_car(pose, p)
    i, r, b = fc.beam(sc, q)
    if i is None: return False
    n = len(sc['ranges_mm'])
    for k in range(max(0, i - 4), min(n, i + 5)):
        x = sc['ranges_mm'][k] / 1000
        if x > 0 and abs(x - r) < fc.RAD + 0.15: return True
    return False

def analyse(path, all_events=False):
    ticks, scans, events = fc.load(path)
    tt = [k['t'] for k in ticks]; st = [s['t'] for s in scans]
    out = []
    for ev in events:
        if ev.get('within_stopping') and not all_events: continue
        pid, tc = ev['id'], ev['t']
        ic, ia = fc.contact_and_appearance(ticks, tt, pid, tc)
        ta = ticks[ia]['t']
        # first scan that sees him
        seen = None
        for js in range(bisect.bisect_left(st, ta - 1e-6), len(scans)):
            sc = scans[js]
            if sc['t'] > tc + 1e-6: break
            k = ticks[min(len(ticks) - 1, bisect.bisect_left(tt, sc['t'] - 1e-6))]
            p = {x[0]: x for x in k['peds']}.get(pid)
            if p and seen_in(sc, k['pose'], (p[1], p[2])): seen = sc['t']; break
        # command brake onset: first tick >= ta where cmd.v drops by > 0.005 vs previous tick
        cmd_brake = None
        for i in range(max(ia, 1), ic + 1):
            c0, c1 = ticks[i - 1]['cmd'][0], ticks[i]['cmd'][0]
            if c1 < c0 - 0.005:
                cmd_brake = ticks[i]['t']
                break
        # avoided drop (the target before the limiter)
        av_drop = None
        for i in range(max(ia, 1), ic + 1):
            if ticks[i]['avoided'][0] < ticks[i]['cmd'][0] - 0.02 or ticks[i]['avoided'][0] < ticks[i-1]['avoided'][0] - 0.05:
                av_drop = ticks[i]['t']; break
        # true decel onset and reaching 0.7
        dec = dec7 = None
        for i in range(max(ia, 1), ic + 1):
            a = (ticks[i]['v'] - ticks[i - 1]['v']) / (ticks[i]['t'] - ticks[i - 1]['t'])
            if dec is None and a < -0.1 and (cmd_brake is not None and ticks[i]['t'] >= cmd_brake): dec = ticks[i]['t']
            if dec7 is None and a < -0.7: dec7 = ticks[i]['t']
        r = lambda x: None if x is None else round(x - ta, 2)
        ka = ticks[ia]; pa = {p[0]: p for p in ka['peds']}[pid]
        q = fc.to_car(ka['pose'], (pa[1], pa[2]))
        out.append({'f': path.split('/')[-1], 't': tc, 'id': pid, 'ws': ev.get('within_stopping'), 'present': round(tc - ta, 2),
                    'gap0': round(fc.gap(q), 2), 'brg': round(math.degrees(math.atan2(q[1], q[0] - fc.LX))),
                    'v0': ka['v'], 'vc': ev['car_speed'], 'close': ev['car_closing_speed'],
                    'seen': r(seen), 'avoid_cut': r(av_drop), 'cmd_brake': r(cmd_brake), 'decel': r(dec), 'decel07': r(dec7)})
    return out

if __name__ == '__main__':
    allev = '--all' in sys.argv
    for f in [a for a in sys.argv[1:] if not a.startswith('--')]:
        for x in analyse(f, allev): print(json.dumps(x))
