#!/usr/bin/python3
"""Real-time soak (docs/timing.md, "Soak"): the long scenarios with --realtime, back to back,
for at least --minutes, each run's memory sampled while it runs.

Every run: outcome, control and vision activation lateness p99/max, deadline misses, host
stalls, and the process's resident memory (VmRSS) a few seconds in and at its end. The table at
the end compares the first and the last runs and gives the largest growth of RSS within a run;
the exit status is 1 when a run did not complete or missed a deadline, or memory grew by more
than --max-growth-kib within a run.

Usage:
    realtime_soak.py [--emu BIN] [--minutes 30] [--out DIR] [--scenarios a,b,...] [--set k=v ...]
                     [--markdown FILE]
"""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LONG = ['sine_feedforward', 'traded_eol', 'door_polishing', 'corner_force_only']


def rss_kib(pid):
    try:
        with open(f'/proc/{pid}/status') as f:
            for line in f:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def one_run(emu, scenario, out, sets):
    cmd = [emu, 'run', os.path.join(ROOT, 'host_emu', 'scenarios', scenario + '.toml'), '--out', out, '--realtime',
           '--no-plots', '--quiet']
    for s in sets:
        cmd += ['--set', s]
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    early, last = None, None
    while p.poll() is None:
        r = rss_kib(p.pid)
        if r is not None:
            last = r
            if early is None and time.monotonic() - t0 > 3.0:
                early = r
        time.sleep(0.5)
    err = p.stderr.read()
    if p.returncode != 0:
        return {'scenario': scenario, 'outcome': f'exit {p.returncode}', 'error': err.strip()[-300:]}
    with open(os.path.join(out, 'summary.json')) as f:
        j = json.load(f)
    t = j['timing']
    return {'scenario': scenario, 'outcome': j['outcome'], 'reason': j['reason'],
            'sim_s': j['sim_time_s'], 'wall_s': j['wall_time_s'],
            'ctl_p99': t['control']['lateness_us']['p99'], 'ctl_max': t['control']['lateness_us']['max'],
            'vis_p99': t['vision']['lateness_us']['p99'], 'vis_max': t['vision']['lateness_us']['max'],
            'misses': t['control']['deadline_misses'] + t['vision']['deadline_misses'],
            'stalls': t['host_stalls']['count'], 'stall_max_ms': t['host_stalls']['max_ms'],
            'rss_early_kib': early, 'rss_end_kib': last}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--emu', default=os.path.join(ROOT, 'build/host/bin/visforce-emu'))
    ap.add_argument('--minutes', type=float, default=30.0)
    ap.add_argument('--out', default='/tmp/visforce-soak')
    ap.add_argument('--scenarios', default=','.join(LONG))
    ap.add_argument('--set', action='append', default=[], help='scenario override for every run')
    ap.add_argument('--max-growth-kib', type=int, default=1024)
    ap.add_argument('--markdown', help='also write the table as Markdown here')
    a = ap.parse_args()
    scen = [s for s in a.scenarios.split(',') if s]
    os.makedirs(a.out, exist_ok=True)
    runs = []
    t0 = time.monotonic()
    while time.monotonic() - t0 < a.minutes * 60.0:
        s = scen[len(runs) % len(scen)]
        r = one_run(a.emu, s, os.path.join(a.out, f'{len(runs):03d}_{s}'), a.set)
        runs.append(r)
        print(json.dumps(r), flush=True)
    with open(os.path.join(a.out, 'soak.json'), 'w') as f:
        json.dump({'minutes': (time.monotonic() - t0) / 60.0, 'runs': runs}, f, indent=1)
    ok = [r for r in runs if 'ctl_p99' in r]
    bad = [r for r in runs if r['outcome'] != 'completed' or r.get('misses', 1) > 0]
    growth = [r['rss_end_kib'] - r['rss_early_kib'] for r in ok if r['rss_early_kib'] and r['rss_end_kib']]
    lines = [f'{len(runs)} runs in {(time.monotonic() - t0) / 60.0:.1f} min; not completed or late: {len(bad)}',
             '', '| run | scenario | outcome | control p99 / max µs | vision p99 / max µs | misses | host stalls (max ms) | RSS early → end KiB |',
             '|---|---|---|---|---|---|---|---|']
    for i, r in enumerate(runs):
        if i < 4 or i >= len(runs) - 4:
            if 'ctl_p99' in r:
                lines.append(f'| {i} | {r["scenario"]} | {r["outcome"]} | {r["ctl_p99"]} / {r["ctl_max"]} | {r["vis_p99"]} / '
                             f'{r["vis_max"]} | {r["misses"]} | {r["stalls"]} ({r["stall_max_ms"]:.1f}) | '
                             f'{r["rss_early_kib"]} → {r["rss_end_kib"]} |')
            else:
                lines.append(f'| {i} | {r["scenario"]} | {r["outcome"]} | | | | | |')
        elif i == 4:
            lines.append('| ... | | | | | | | |')
    if ok:
        lines += ['', f'control lateness p99 over all runs: {max(r["ctl_p99"] for r in ok)} µs at worst, max '
                      f'{max(r["ctl_max"] for r in ok)} µs; largest RSS growth within a run: {max(growth) if growth else 0} KiB']
    text = '\n'.join(lines)
    print(text)
    if a.markdown:
        with open(a.markdown, 'w') as f:
            f.write(text + '\n')
    return 1 if bad or (growth and max(growth) > a.max_growth_kib) else 0


if __name__ == '__main__':
    sys.exit(main())
