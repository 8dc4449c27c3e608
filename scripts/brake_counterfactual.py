#!/usr/bin/env python3
"""Counterfactual of the limiter's brake onset (docs/execution.md, session 7) on the contacts of reaction_chain.py:
on the logged path with the logged pedestrian, the car (logged speed at the appearance) starts braking at the
logged avoidance cut (else the first scan that saw him) through (ramp) the command ramp a_brake 2 m/s^2, j_brake
10 m/s^3 per 0.05 s tick, or (lead) the brake lead: the drive asked for a deceleration growing at 0.8 j_brake,
the command never below 0 and (session 8, command_limiter.cpp) never dropping faster than a_brake per tick;
both behind the simulated servo (tau 0.3 s, |a| <= 0.8 m/s^2). The constants are fresh_contacts.py's. Prints per contact
('stops' | 'contact', t after the appearance, closing speed along the heading) and the count still at fault
(closing > 0.05 m/s). Usage: scripts/brake_counterfactual.py run1.jsonl [run2.jsonl ...]"""
import bisect
import importlib.util
import math
import os
import sys

_here = os.path.dirname(os.path.abspath(__file__))
def _load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(_here, name + '.py'))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m
fc = _load('fresh_contacts')
rc = _load('reaction_chain')
DT = 0.05  # control period (s)
G = (1 - math.exp(-DT / fc.TAU)) / DT

def run(ticks, s_path, pid, ia, lat, mode):
    ta = ticks[ia]['t']; v = v0 = abs(ticks[ia]['v']); sb = s_path[ia]; t = ta; h = 0.005
    vc, ac = v, 0.0; acar = 0.0; cmd = v
    for i in range(ia, len(ticks) - 1):
        tn = ticks[i + 1]['t']
        while t < tn - 1e-9:
            if t - ta >= lat:
                k = int(round((t - ta - lat) / h))
                if k % 10 == 0:  # a control tick every 0.05 s
                    ac = min(fc.A_BRAKE, ac + fc.J_BRAKE * DT); vc = max(0.0, vc - ac * DT)
                    if mode == 'ramp':
                        cmd = vc
                    else:  # lead: ask the drive for a decel growing at 0.8 j_brake, never below 0, floored
                        acar = min(fc.A_BRAKE, acar + 0.8 * fc.J_BRAKE * DT)
                        cmd = max(min(vc, max(0.0, v - acar / G)), cmd - fc.A_BRAKE * DT)
                tgt = cmd
            else:
                tgt = v0; cmd = v0; vc = v0
            dv = max(-fc.AMAX * h, min(fc.AMAX * h, (tgt - v) * min(1.0, h / fc.TAU)))
            v += dv; sb += v * h; t += h
        if v <= 0.05: return ('stops', round(t - ta, 2), 0.0)
        pose = ticks[min(len(ticks) - 1, bisect.bisect_left(s_path, sb))]['pose']
        p = {x[0]: x for x in ticks[i + 1]['peds']}.get(pid)
        if p is None: continue
        q = fc.to_car(pose, (p[1], p[2]))
        if fc.gap(q) <= 0.0:
            dx = max(fc.FX0 - q[0], 0.0, q[0] - fc.FX1); dy = max(-fc.HW - q[1], 0.0, q[1] - fc.HW)
            n = math.hypot(dx, dy)
            nx = (dx / n if q[0] > fc.FX1 else -dx / n) if n > 0 else (1.0 if q[0] > 0.6 else -1.0)
            return ('contact', round(t - ta, 2), round(v * nx, 3))
        if t - ta > 4.0: break
    return ('stops', round(t - ta, 2), 0.0)

tot = {'ramp': 0, 'lead': 0}
n_rows = 0
for f in sys.argv[1:]:
    rs = rc.analyse(f)
    n_rows += len(rs)
    ticks = fc.load(f)[0]
    tt = [k['t'] for k in ticks]
    s_path = [0.0]
    for a, b in zip(ticks, ticks[1:]): s_path.append(s_path[-1] + math.hypot(b['pose'][0] - a['pose'][0], b['pose'][1] - a['pose'][1]))
    for r in rs:
        ia = bisect.bisect_left(tt, r['t'] - r['present'] - 1e-6)
        lat = r['avoid_cut'] if r['avoid_cut'] is not None else (r['seen'] or 0.0)
        res = {m: run(ticks, s_path, r['id'], ia, lat, m) for m in ('ramp', 'lead')}
        for m in res:
            if res[m][0] == 'contact' and res[m][2] > 0.05: tot[m] += 1
        print(os.path.basename(f), r['t'], 'lat %.2f' % lat, 'ramp', res['ramp'], 'lead', res['lead'])
print('at fault (closing > 0.05) of', n_rows, tot)
