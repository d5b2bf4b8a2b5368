#!/usr/bin/env python3
"""The adaptive cruise speed against constant set-points (issue 16, item 3; docs/skills.md).

Part 1, E.1 (sine_adaptive.toml against sine_feedforward.toml at constant set-points), seeds 1..N:
    outcome, force.max_abs_error_N, speed.mean_mm_s and force.following_s per run, and the share
    of seeds that complete without contact loss within the force bound.
Part 2, other shapes (--shapes): the E.2 plate and random outlines of contour_benchmark.py (its
    corner_vision.toml with the §6.5 pairing), each at the constant set-points and adaptive.

Usage:
    adaptive_speed.py [--emu BIN] [--out DIR] [--seeds 1-20] [--constant 45,75] [--cruise 150]
                      [--shapes] [--random 1-20] [--shape-constant 25,50] [--shape-cruise 100]
                      [--bound-n 10] [--markdown FILE] [-j 2]

Exit status 0 when every adaptive E.1 run completes without contact loss within the bound.
"""

import argparse
import concurrent.futures
import importlib.util
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCEN = os.path.join(ROOT, 'host_emu', 'scenarios')


def load_benchmark():
    spec = importlib.util.spec_from_file_location('contour_benchmark',
                                                  os.path.join(ROOT, 'tools', 'scripts', 'contour_benchmark.py'))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def run(emu, scenario, out, sets):
    cmd = [emu, 'run', scenario, '--out', out, '--no-plots', '--quiet']
    for s in sets:
        cmd += ['--set', s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    try:
        with open(os.path.join(out, 'summary.json')) as f:
            d = json.load(f)
    except OSError:
        return dict(outcome='error', reason=p.stderr.strip()[:200])
    f = d['force']
    return dict(outcome=d['outcome'], reason=d.get('reason', ''), err=f['max_abs_error_N'],
                lost=f['contact_lost_s'] + d.get('truth', {}).get('contact_lost_s', 0.0),
                mean=d.get('speed', {}).get('mean_mm_s', 0.0), t=f['following_s'], distance=d['distance_mm'])


def ok(r, bound):
    return r['outcome'] == 'completed' and r['lost'] == 0 and r['err'] <= bound


def summary_row(label, rs, bound):
    good = [r for r in rs if ok(r, bound)]
    done = [r for r in rs if r['outcome'] == 'completed']
    errs = [r['err'] for r in rs if 'err' in r]
    means = [r['mean'] for r in done]
    ts = [r['t'] for r in done]
    med = lambda v: f'{statistics.median(v):.1f}' if v else '—'
    return (f'| {label} | {len(good)}/{len(rs)} | {len(done)}/{len(rs)} | '
            f'{min(errs):.1f}–{max(errs):.1f} | {med(means)} | {med(ts)} |' if errs else f'| {label} | 0/{len(rs)} | | | | |')


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--emu', default=os.path.join(ROOT, 'build', 'host', 'bin', 'visforce-emu'))
    ap.add_argument('--out', default=os.path.join(ROOT, 'build', 'adaptive_speed'))
    ap.add_argument('--seeds', default='1-20')
    ap.add_argument('--constant', default='45,75')
    ap.add_argument('--cruise', default='150')
    ap.add_argument('--shapes', action='store_true')
    ap.add_argument('--random', default='1-20')
    ap.add_argument('--shape-constant', default='25,50')
    ap.add_argument('--shape-cruise', default='100')
    ap.add_argument('--bound-n', type=float, default=10.0)
    ap.add_argument('--markdown')
    ap.add_argument('-j', type=int, default=os.cpu_count() or 2)
    a = ap.parse_args()
    bm = load_benchmark()
    parse_range = bm.parse_range
    seeds = parse_range(a.seeds)
    jobs = []  # (group, label, scenario, out, sets)
    for v in [float(x) for x in a.constant.split(',') if x]:
        for s in seeds:
            jobs.append(('E.1', f'constant {v:.0f} mm/s', os.path.join(SCEN, 'sine_feedforward.toml'),
                         os.path.join(a.out, f'e1_const{v:.0f}_s{s}'), [f'task.x.velocity={v}', f'scenario.seed={s}']))
    for v in [float(x) for x in a.cruise.split(',') if x]:
        for s in seeds:
            jobs.append(('E.1', f'adaptive, cruise {v:.0f} mm/s', os.path.join(SCEN, 'sine_adaptive.toml'),
                         os.path.join(a.out, f'e1_adapt{v:.0f}_s{s}'), [f'task.x.velocity={v}', f'scenario.seed={s}']))
    if a.shapes:
        cases = ['E.2'] + [f'random:{s}' for s in parse_range(a.random)]
        for case in cases:
            base = bm.case_sets(a.emu, case)('6.5') + bm.PAIRINGS['6.5'] + ['scenario.duration_s=300']
            for v in [float(x) for x in a.shape_constant.split(',') if x]:
                jobs.append((case, f'constant {v:.0f}', bm.SCENARIO, os.path.join(a.out, f'{case.replace(":", "_")}_c{v:.0f}'),
                             base + [f'task.x.velocity={v}']))
            v = float(a.shape_cruise)
            jobs.append((case, f'adaptive {v:.0f}', bm.SCENARIO, os.path.join(a.out, f'{case.replace(":", "_")}_a{v:.0f}'),
                         base + [f'task.x.velocity={v}', 'task.x.adaptive=1', f'firmware.safety.task_speed_mm_s={v + 10.0}']))
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.j) as ex:
        results = list(ex.map(lambda j: run(a.emu, j[2], j[3], j[4]), jobs))
    lines = ['| E.1 run | within the bound, no contact loss | completed | max \\|F − F_d\\| (N) | median mean speed (mm/s) | median following_s |',
             '|---|---|---|---|---|---|']
    labels = []
    for (g, l, *_), r in zip(jobs, results):
        if g == 'E.1' and l not in labels:
            labels.append(l)
    for l in labels:
        lines.append(summary_row(l, [r for (g, ll, *_), r in zip(jobs, results) if g == 'E.1' and ll == l], a.bound_n))
    failures = [(j, r) for j, r in zip(jobs, results) if j[0] == 'E.1' and j[1].startswith('adaptive') and not ok(r, a.bound_n)]
    if failures:
        lines += ['', 'Adaptive E.1 runs outside the bound:', '']
        for j, r in failures:
            lines.append(f'- {os.path.basename(j[3])}: {r["outcome"]} {r.get("reason", "")}, max error {r.get("err", 0):.1f} N')
    if a.shapes:
        lines += ['', f'| shape | ' + ' | '.join(sorted({j[1] for j in jobs if j[0] != "E.1"}, key=str)) + ' |']
        cols = sorted({j[1] for j in jobs if j[0] != 'E.1'}, key=str)
        lines.append('|---|' + '---|' * len(cols))
        shapes = []
        for j in jobs:
            if j[0] != 'E.1' and j[0] not in shapes:
                shapes.append(j[0])
        for sh in shapes:
            cells = []
            for c in cols:
                r = next(r for j, r in zip(jobs, results) if j[0] == sh and j[1] == c)
                if r['outcome'] == 'completed':
                    cells.append(f'{r["t"]:.1f} s, {r["err"]:.1f} N' + ('' if r['lost'] == 0 else ', contact lost'))
                else:
                    cells.append(f'{r["outcome"]} ({r.get("reason", "")[:40]}) at {r.get("distance", 0):.0f} mm')
            lines.append(f'| {sh} | ' + ' | '.join(cells) + ' |')
    text = '\n'.join(lines)
    print(text)
    if a.markdown:
        with open(a.markdown, 'w') as f:
            f.write(text + '\n')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
