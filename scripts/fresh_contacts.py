#!/usr/bin/env python3
"""Fresh-contact analysis of `bisnav sim run <scenario> --seed N --json --log run.jsonl` logs (docs/execution.md,
session 6). For every at-fault pedestrian contact whose pedestrian appeared < 2 s before it:
  * the appearance (first tick of his continuous presence: no gap, no > 0.5 m jump, as drivers/sim/collision.cpp),
    his distance to the footprint and bearing from the laser then, the car's speed and mode then;
  * whether the last scan BEFORE he appeared saw the spot free (or it was out of the laser's field);
  * the first scan after the appearance and the first tick whose command was cut (avoided < 0.9 desired);
  * a counterfactual on the logged path with the logged pedestrian: the car brakes at the simulated servo's limit
    (tau, a_max of drivers/sim/vehicle.cpp) from latency L after the appearance, optionally through the command
    limiter's brake ramp (a_brake, j_brake), and whether it still touches him with a closing speed > 0.05 m/s.
The counterfactual's closing speed assumes the car drives along its heading: a side contact reads 0 there (a turning
car's side contacts are decided by the logged closing speed; those pedestrians appeared touching the car anyway).
The vehicle constants below are the CyCab's (config/vehicle/cycab.yaml) and the exec scenarios' servo (speed_tau 0.3).
Usage: scripts/fresh_contacts.py run1.jsonl [run2.jsonl ...]"""
import bisect
import json
import math
import sys

FX0, FX1, HW, LX = -0.35, 1.55, 0.6, 1.55      # footprint x range, half width, laser x (R frame), m
RAD = 0.25                                    # replayed pedestrian radius, m
AMAX, TAU = 0.8, 0.3                          # servo |a| limit (m/s^2) and time constant (s)
A_BRAKE, J_BRAKE = 2.0, 10.0                  # command limiter braking bounds
FRESH_S, AT_FAULT = 2.0, 0.05


def to_car(pose, p):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = p[0] - pose[0], p[1] - pose[1]
    return (c * dx + s * dy, -s * dx + c * dy)


def gap(q):  # distance from a pedestrian disc at q (R frame) to the footprint, m (< 0 = overlap)
    dx = max(FX0 - q[0], 0.0, q[0] - FX1)
    dy = max(-HW - q[1], 0.0, q[1] - HW)
    return math.hypot(dx, dy) - RAD


def load(path):
    ticks, scans, events = [], [], []
    for line in open(path):
        j = json.loads(line)
        if j['type'] == 'tick':
            ticks.append(j)
        elif j['type'] == 'scan':
            scans.append(j)
        elif j['type'] == 'collision' and j.get('what') == 'pedestrian' and j.get('at_fault'):
            events.append(j)
    return ticks, scans, events


def beam(sc, q):  # index and range of the beam towards q (R frame), None when outside the field
    r, b = math.hypot(q[0] - LX, q[1]), math.atan2(q[1], q[0] - LX)
    i = int(round((b - sc['angle_min']) / sc['angle_increment']))
    return (i if 0 <= i < len(sc['ranges_mm']) else None), r, b


def counterfactual(ticks, s_path, pid, ia, lat, ramp):
    """Brake from tick ia after lat s; returns ('stops', t) or ('contact', t, closing speed)."""
    ta = ticks[ia]['t']
    v = v0 = abs(ticks[ia]['v'])
    sb, t, h = s_path[ia], ta, 0.005
    vc, ac = v, 0.0
    for i in range(ia, len(ticks) - 1):
        tn = ticks[i + 1]['t']
        while t < tn - 1e-9:
            tgt = v0
            if t - ta >= lat:
                tgt = 0.0
                if ramp:
                    ac = min(A_BRAKE, ac + J_BRAKE * h)
                    vc = max(0.0, vc - ac * h)
                    tgt = vc
            dv = max(-AMAX * h, min(AMAX * h, (tgt - v) * min(1.0, h / TAU)))
            v += dv
            sb += v * h
            t += h
        if v <= AT_FAULT:
            return ('stops', round(t - ta, 2))
        pose = ticks[min(len(ticks) - 1, bisect.bisect_left(s_path, sb))]['pose']
        p = {x[0]: x for x in ticks[i + 1]['peds']}.get(pid)
        if p is None:
            continue
        q = to_car(pose, (p[1], p[2]))
        if gap(q) <= 0.0:
            # closing speed of a car driving along its heading: v times the x component of the contact normal
            dx = max(FX0 - q[0], 0.0, q[0] - FX1)
            dy = max(-HW - q[1], 0.0, q[1] - HW)
            n = math.hypot(dx, dy)
            nx = (dx / n if q[0] > FX1 else -dx / n) if n > 0 else (1.0 if q[0] > 0.6 else -1.0)
            return ('contact', round(t - ta, 2), round(v * nx, 3))
        if t - ta > 4.0:
            break
    return ('stops', round(t - ta, 2))


def contact_and_appearance(ticks, tt, pid, tc):
    """Tick indices of the contact at time tc and of pedestrian pid's appearance before it (walking back
    while he is present and did not jump > 0.5 m between ticks: a replay respawn is a new appearance)."""
    ic = min(len(ticks) - 1, bisect.bisect_left(tt, tc - 1e-6))
    ia = ic
    while ia > 0:
        prev = {p[0]: p for p in ticks[ia - 1]['peds']}.get(pid)
        cur = {p[0]: p for p in ticks[ia]['peds']}.get(pid)
        if prev is None or cur is None or math.hypot(prev[1] - cur[1], prev[2] - cur[2]) > 0.5:
            break
        ia -= 1
    return ic, ia


def analyse(path):
    ticks, scans, events = load(path)
    tt = [k['t'] for k in ticks]
    st = [sc['t'] for sc in scans]
    s_path = [0.0]
    for a, b in zip(ticks, ticks[1:]):
        s_path.append(s_path[-1] + math.hypot(b['pose'][0] - a['pose'][0], b['pose'][1] - a['pose'][1]))
    out = []
    for ev in events:
        pid, tc = ev['id'], ev['t']
        ic, ia = contact_and_appearance(ticks, tt, pid, tc)
        ta = ticks[ia]['t']
        if tc - ta >= FRESH_S:
            continue
        ka = ticks[ia]
        pa = {p[0]: p for p in ka['peds']}[pid]
        q = to_car(ka['pose'], (pa[1], pa[2]))
        before = 'no scan'
        js = bisect.bisect_left(st, ta - 1e-6)
        if js > 0:
            sc = scans[js - 1]
            k = ticks[min(len(ticks) - 1, bisect.bisect_left(tt, sc['t'] - 1e-6))]
            i, r, b = beam(sc, to_car(k['pose'], (pa[1], pa[2])))
            if i is None:
                before = 'out of the field (%.0f deg)' % math.degrees(b)
            else:
                rs = [x / 1000 if x > 0 else 99.0 for x in sc['ranges_mm'][max(0, i - 2):i + 3]]
                before = ('seen free' if min(rs) > r + RAD else 'return at %.2f m' % min(rs)) + ' (spot %.2f m)' % r
        first_scan = next((x - ta for x in st if x >= ta - 1e-6), None)
        cut = next((k['t'] - ta for k in ticks[ia:ic + 1]
                    if k.get('desired', [0])[0] > 0.1 and k.get('avoided', [0])[0] < 0.9 * k['desired'][0]), None)
        ls = first_scan or 0.0
        cf = {}
        for name, lat, ramp in [('L0', 0.0, False), ('scan', ls, False), ('scan+tick', ls + 0.05, False),
                                ('scan+ramp', ls, True), ('scan+tick+ramp', ls + 0.05, True)]:
            cf[name] = counterfactual(ticks, s_path, pid, ia, lat, ramp)
        out.append({'file': path.split('/')[-1], 't': tc, 'id': pid, 'present_s': round(tc - ta, 2),
                    'gap_m': round(gap(q), 2), 'bearing_deg': round(math.degrees(math.atan2(q[1], q[0] - LX))),
                    'v_at_appearance': ka['v'], 'mode': ka.get('mode'), 'before': before,
                    'first_scan_s': None if first_scan is None else round(first_scan, 2),
                    'command_cut_s': None if cut is None else round(cut, 2),
                    'closing_logged': ev['car_closing_speed'], 'pedestrian_closing': ev['pedestrian_closing_speed'],
                    'counterfactual': cf})
    return out


if __name__ == '__main__':
    for f in sys.argv[1:]:
        for r in analyse(f):
            print(json.dumps(r))
