#!/usr/bin/python3
"""Speed sweeps of the skills' experiments in the emulator (issue 8 report numbers).

  skill_sweep.py sine   --emu BIN [--out DIR]   highest speed keeping contact with
                                                force.max_abs_error_N <= 15, with feedforward
                                                (host_emu/scenarios/sine_feedforward.toml) and
                                                feedback only (host_emu/scenarios/sine_feedback.toml)
  skill_sweep.py corner --emu BIN [--out DIR]   force-only corner at several speeds

The speeds run as one `visforce-emu sweep` (lockstep, seeded, in parallel on every core; -j to
limit) over --grid task.x.velocity=...; the table printed lists each run's force numbers.
"""
import argparse
import csv
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def sweep(emu, scenario, out, speeds, extra=(), limit=15.0, jobs=0):
    # One `visforce-emu sweep` over the speeds (in parallel); the table reads each run's summary.
    # The time limit is long enough for the slowest speed (the runs end when the program does).
    cmd = [emu, 'sweep', scenario, '--out', out, '--grid', 'task.x.velocity=' + ','.join(str(v) for v in speeds),
           '--set', f'scenario.duration_s={20.0 + 1000.0 / min(speeds):.0f}', '--no-plots', '--quiet']
    if jobs:
        cmd += ['-j', str(jobs)]
    for s in extra:
        cmd += ['--set', s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode == 2:
        raise RuntimeError(p.stderr)
    with open(os.path.join(out, 'sweep.csv'), newline='') as f:
        rows = list(csv.DictReader(f))
    best = None
    print(f'{"v mm/s":>7} {"outcome":>10} {"max|e| N":>9} {"min N":>7} {"max N":>7} {"lost s":>7} {"truth lost":>10}')
    for r in rows:
        v = float(r['task.x.velocity'])
        if r['outcome'] == 'missing':
            print(f'{v:7.0f} {"missing":>10} (see {os.path.join(out, r["dir"])}.log)')
            continue
        with open(os.path.join(out, r['dir'], 'summary.json')) as f:
            d = json.load(f)
        f = d['force']
        lost = f['contact_lost_s'] + d['truth']['contact_lost_s']
        good = d['outcome'] == 'completed' and lost == 0 and f['max_abs_error_N'] <= limit
        print(f'{v:7.0f} {d["outcome"]:>10} {f["max_abs_error_N"]:9.1f} {f["min_N"]:7.1f} {f["max_N"]:7.1f} '
              f'{f["contact_lost_s"]:7.2f} {d["truth"]["contact_lost_s"]:10.2f} {"ok" if good else ""}')
        if good:
            best = v if best is None else max(best, v)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('what', choices=['sine', 'corner'])
    ap.add_argument('--emu', default=os.path.join(ROOT, 'build/host/bin/visforce-emu'))
    ap.add_argument('--out', default='/tmp/visforce-skill-sweep')
    ap.add_argument('-j', '--jobs', type=int, default=0, help='runs at a time (default: every core)')
    a = ap.parse_args()
    if a.what == 'sine':
        speeds = [10, 15, 20, 25, 30, 40, 50, 60, 70, 75, 80, 90, 100]
        print('feedforward (sine_feedforward.toml):')
        ff = sweep(a.emu, os.path.join(ROOT, 'host_emu/scenarios/sine_feedforward.toml'), os.path.join(a.out, 'ff'), speeds, jobs=a.jobs)
        print('feedback only (sine_feedback.toml):')
        fb = sweep(a.emu, os.path.join(ROOT, 'host_emu/scenarios/sine_feedback.toml'), os.path.join(a.out, 'fb'), speeds, jobs=a.jobs)
        print(f'highest speed with contact kept and max |F - F_d| <= 15 N: feedforward {ff} mm/s, feedback only {fb} mm/s')
    else:
        speeds = [5, 10, 15, 20, 30, 50]
        sweep(a.emu, os.path.join(ROOT, 'host_emu/scenarios/corner_force_only.toml'), os.path.join(a.out, 'corner'), speeds, jobs=a.jobs)
    return 0


if __name__ == '__main__':
    sys.exit(main())
