#!/usr/bin/python3
"""Scenario acceptance checks of the skills (issue 8): runs `visforce-emu run` in lockstep on a
scenario and checks numbers of its summary.json (and, for some checks, its CSV logs).

  skill_check.py --emu BIN --scenario FILE --out DIR [--set k=v ...]
                 [--expect 'force.max_abs_error_N <= 10' ...] [--special NAME ...]

An --expect is `dotted.key OP number` with OP one of <= < >= > ==, or `dotted.key == "text"`.
A --special is a named check of the logs (see SPECIALS). Prints every number it checks; exits
1 on the first failed check set (after printing all of them), 2 on a usage or run error.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import tomllib
import sys


def lookup(d, key):
    for part in key.split('.'):
        if not isinstance(d, dict) or part not in d:
            raise KeyError(key)
        d = d[part]
    return d


def check_expect(summary, expr):
    m = re.fullmatch(r'\s*([\w.]+)\s*(<=|>=|==|<|>)\s*(.+?)\s*', expr)
    if not m:
        raise ValueError('bad --expect: ' + expr)
    key, op, rhs = m.groups()
    value = lookup(summary, key)
    if rhs.startswith('"'):
        want = rhs.strip('"')
        ok = op == '==' and value == want
    else:
        want = float(rhs)
        if value is None:
            ok = False
        else:
            ok = {'<=': value <= want, '<': value < want, '>=': value >= want, '>': value > want,
                  '==': value == want}[op]
    return ok, f'{key} = {value} (want {op} {rhs})'


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def subtasks_in_order(out, summary):
    """traded_eol: every subtask ran, in program order, and ended by its own until-condition."""
    c = rows(os.path.join(out, 'control.csv'))
    seq = []
    for r in c:
        if r['phase'] != 'running':
            continue
        s = int(r['subtask'])
        if not seq or seq[-1] != s:
            seq.append(s)
    n = summary.get('subtasks', {}).get('count')
    ok = seq == list(range(len(seq))) and (n is None or len(seq) == n)
    fired = summary.get('subtasks', {}).get('ended_by')
    if fired is not None:
        ok = ok and all(f == 'until' for f in fired)
    ok = ok and summary.get('reason') == 'program finished'
    return ok, f'subtask order {seq}, ended by {fired}, reason {summary.get("reason")}'


def corner_taken(out, summary):
    """corner_vision: in the main subtask the corner is detected (event 1) and the planner goes
    slow_down (2) → corner (3) → speed_up (4) → normal (0), in that order."""
    c = rows(os.path.join(out, 'control.csv'))
    main = max(int(r['subtask']) for r in c if r['phase'] == 'running')
    seen = []
    for r in c:
        if int(r['subtask']) != main or not r['events']:
            continue
        for ev in r['events'].split(';'):
            code, value = ev.split(':')
            if code == '1':
                seen.append('detected')
            elif code == '3':
                seen.append({0: 'normal', 1: 'look_ahead', 2: 'slow_down', 3: 'corner', 4: 'speed_up'}[int(float(value))])
    want = ['detected', 'slow_down', 'corner', 'speed_up', 'normal']
    it = iter(seen)
    ok = all(w in it for w in want)
    return ok, 'events ' + ' '.join(seen)


def approach_numbers(out, axis='Fx', desired=-30.0):
    c = [r for r in rows(os.path.join(out, 'control.csv')) if r['phase'] == 'running']
    t0 = float(c[0]['t_s'])
    t90 = None
    peak = 0.0
    for r in c:
        f = float(r[axis])
        peak = min(peak, f) if desired < 0 else max(peak, f)
        if t90 is None and f * (1 if desired > 0 else -1) >= 0.9 * abs(desired):
            t90 = float(r['t_s']) - t0
    return t90, peak


def guarded_faster(out, summary, compare=None):
    """guarded_approach: contact (90 % of F_d) reached with the force overshooting by at most
    20 % of |F_d|, at least three times faster than the force-only approach from the same start."""
    desired = summary['force']['desired_N']
    axis = 'F' + summary['force']['axis']
    t, peak = approach_numbers(out, axis, desired)
    tc, _ = approach_numbers(compare, axis, desired) if compare else (None, None)
    overshoot = (abs(peak) - abs(desired)) / abs(desired)
    ok = t is not None and overshoot <= 0.20 and tc is not None and tc >= 3.0 * t
    return ok, (f'contact (90 %) after {t} s, force-only {tc} s (ratio {tc / t if t and tc else None}), '
                f'peak {peak:.1f} N: overshoot {100 * overshoot:.1f} % of |F_d|')


# The scenario under test (TOML), so that the checks take the workpiece's geometry from it.
SCENARIO = {}


def workpiece(key, default):
    return SCENARIO.get('plant', {}).get('workpiece', {}).get(key, default)


def curvature_m9(out, summary):
    """constant_curved: the curvature of the logged path fitted over m = 15, 11, 9, 5 entries
    (tools/scripts/skill_curvature.py, plotted to curvature.png in the run's folder); on every
    constant-curvature arc within 5 % of the truth for m >= 9."""
    here = os.path.dirname(os.path.abspath(__file__))
    script = os.path.join(here, '..', '..', 'tools', 'scripts', 'skill_curvature.py')
    x, y, _ = workpiece('position_mm', [900.0, -150.0, 0.0])
    r_t = SCENARIO.get('plant', {}).get('tool', {}).get('radius_mm', 12.5)
    p = subprocess.run(['/usr/bin/python3', script, out, '--check', '--plot', os.path.join(out, 'curvature.png'),
                        '--origin', f'{x},{y}', '--yaw', str(workpiece('yaw_deg', 135.0)), '--r-t', str(r_t)],
                       capture_output=True, text=True)
    print(p.stdout.strip())
    return p.returncode == 0, 'see the table above (mean error on each arc, m >= 9 must be <= 5 %)'


def door_normal(out, summary):
    """door_polishing: in the main subtask the tool's z axis stays within 2° of the door's
    surface normal (cylinder of `radius` about the door frame's x axis at z = -radius, door frame
    at `door`, yaw 0: host_emu/scenarios/door_polishing.toml); reports the normal force's mean,
    standard deviation, peak to peak and dominant oscillation frequency."""
    door = workpiece('position_mm', [700.0, 0.0, 450.0])
    radius = workpiece('door_radius_mm', 1000.0)
    c = [r for r in rows(os.path.join(out, 'control.csv')) if r['phase'] == 'running']
    main = max(int(r['subtask']) for r in c)
    worst = 0.0
    fz = []
    for r in c:
        if int(r['subtask']) != main:
            continue
        ax, ay, az = float(r['ax_rad']), float(r['ay_rad']), float(r['az_rad'])
        z = (math.cos(az) * math.sin(ay) * math.cos(ax) + math.sin(az) * math.sin(ax),
             math.sin(az) * math.sin(ay) * math.cos(ax) - math.cos(az) * math.sin(ax),
             math.cos(ay) * math.cos(ax))
        y_, z_ = float(r['y_mm']) - door[1], float(r['z_mm']) - door[2]
        h = math.hypot(y_, z_ + radius)
        n = (0.0, y_ / h, (z_ + radius) / h)
        dot = -(z[0] * n[0] + z[1] * n[1] + z[2] * n[2])  # task z points into the door
        worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, dot)))))
        fz.append(float(r['Fz']))
    mean = sum(fz) / len(fz)
    std = math.sqrt(sum((f - mean) ** 2 for f in fz) / len(fz))
    freq = None
    try:
        import numpy as np
        spec = np.abs(np.fft.rfft(np.array(fz) - mean))
        f = np.fft.rfftfreq(len(fz), 0.01)
        k = 1 + int(np.argmax(spec[1:]))
        freq = float(f[k])
    except ImportError:
        pass
    ok = worst <= 2.0
    return ok, (f'tool normal within {worst:.2f}° of the surface normal; force mean {mean:.2f} N, '
                f'std {std:.2f} N, peak to peak {max(fz) - min(fz):.2f} N, dominant frequency {freq} Hz')


def alignment_steps(out, summary, f_px_per_mm=6.146 / 0.011):
    """alignment_rectangle: the skill reports steps 1, 2, 3, 4 and done (events 4 and 5) in order;
    at the done event the optical axis meets the marker's centre within 1 px (truth from
    world.csv) and the true plane-orientation error (the optical axis against the marker's
    normal) is below 0.5°."""
    marker = workpiece('position_mm', [900.0, 0.0, 300.0])
    c = rows(os.path.join(out, 'control.csv'))
    steps = []
    t_done = None
    for r in c:
        for ev in (r['events'].split(';') if r['events'] else []):
            code, value = ev.split(':')
            if code == '4':
                steps.append(int(float(value)))
            elif code == '5' and t_done is None:
                t_done = float(r['t_s'])
    if t_done is None and summary.get('reason') == 'program finished':
        # The until-clause fires on the features the skill publishes at done, before its
        # control hook could report the event: the end of the program is the done time.
        t_done = max(float(r['t_s']) for r in c if r['phase'] == 'running')
    w = None
    if t_done is not None:
        for r in rows(os.path.join(out, 'world.csv')):
            if float(r['t_s']) >= t_done:
                w = r
                break
    if w is None:
        return False, f'steps {steps}, never done'
    cx, cy, cz = float(w['cam_x_mm']), float(w['cam_y_mm']), float(w['cam_z_mm'])
    ax, ay = float(w['axis_x_mm']), float(w['axis_y_mm'])
    depth = cz - marker[2]
    tilt = math.degrees(math.atan2(math.hypot(ax - cx, ay - cy), depth))
    centre_px = math.hypot(ax - marker[0], ay - marker[1]) * f_px_per_mm / depth
    ok = steps[:4] == [1, 2, 3, 4] and centre_px < 1.0 and tilt < 0.5
    return ok, (f'steps {steps}, done at {t_done:.2f} s: centre error {centre_px:.2f} px, '
                f'plane orientation error {tilt:.2f} deg, camera {depth:.1f} mm above the marker')


SPECIALS = {'alignment_steps': alignment_steps, 'door_normal': door_normal, 'curvature_m9': curvature_m9, 'subtasks_in_order': subtasks_in_order, 'corner_taken': corner_taken, 'guarded_faster': guarded_faster}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--emu', required=True)
    ap.add_argument('--scenario', required=True)
    ap.add_argument('--out', required=True)
    ap.add_argument('--set', action='append', default=[])
    ap.add_argument('--expect', action='append', default=[])
    ap.add_argument('--special', action='append', default=[])
    ap.add_argument('--compare', help='a second scenario run from the same start (guarded_faster)')
    a = ap.parse_args()
    with open(a.scenario, 'rb') as f:
        SCENARIO.update(tomllib.load(f))
    compare_out = None
    if a.compare:
        compare_out = a.out + '-compare'
        p = subprocess.run([a.emu, 'run', a.compare, '--out', compare_out], capture_output=True, text=True)
        print(p.stdout.strip())
        if p.returncode != 0:
            print(p.stderr, file=sys.stderr)
            return 2
    cmd = [a.emu, 'run', a.scenario, '--out', a.out]
    for s in a.set:
        cmd += ['--set', s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    print(' '.join(cmd))
    print(p.stdout.strip())
    if p.returncode != 0:
        print(p.stderr, file=sys.stderr)
        return 2
    with open(os.path.join(a.out, 'summary.json')) as f:
        summary = json.load(f)
    failed = 0
    for e in a.expect:
        ok, msg = check_expect(summary, e)
        print(('ok    ' if ok else 'FAIL  ') + msg)
        failed += not ok
    for name in a.special:
        fn = SPECIALS[name]
        ok, msg = fn(a.out, summary, compare_out) if name == 'guarded_faster' else fn(a.out, summary)
        print(('ok    ' if ok else 'FAIL  ') + name + ': ' + msg)
        failed += not ok
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
