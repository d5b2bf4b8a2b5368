#!/usr/bin/python3
"""Plots of a sweep (visforce-emu sweep / sweep-merge): DIR/sweep.csv → DIR/sweep_<metric>.png.

One figure per metric over the first grid key: for every combination of the other grid keys a
line through the seeds' mean, with the seeds' min-max as a band and each run as a dot (a run
that did not complete drawn as a cross). Values of the first key that are all numbers go on a
numeric axis, others on a categorical one.

Usage: plot_sweep.py DIR
"""
import csv
import os
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

METRICS = [
    ('force_max_abs_error_N', 'max |F - F_d| (N)'),
    ('force_rms_error_N', 'rms force error (N)'),
    ('contact_lost_s', 'contact lost (s)'),
    ('path_match_max_error_mm', 'path match max error (mm)'),
    ('speed_mean_mm_s', 'mean speed (mm/s)'),
    ('sim_time_s', 'simulated time (s)'),
]
FIXED = {'seed', 'outcome', 'reason', 'dir', 'force_mean_N', 'truth_contact_lost_s', 'path_match_rms_error_mm',
         'distance_mm', 'wall_time_s'}


def number(s):
    try:
        return float(s)
    except ValueError:
        return None


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    with open(os.path.join(d, 'sweep.csv'), newline='') as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f'{d}/sweep.csv: no runs')
    header = list(rows[0].keys())
    keys = header[:header.index('seed')]
    first, others = keys[0], keys[1:]
    xs = list(dict.fromkeys(r[first] for r in rows))
    numeric = all(number(x) is not None for x in xs)
    pos = {x: (number(x) if numeric else i) for i, x in enumerate(xs)}
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    for metric, label in METRICS:
        if metric not in header:
            continue
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for gkey, grs in groups.items():
            name = ', '.join(f'{k}={v}' for k, v in zip(others, gkey)) or None
            line_x, mean, lo, hi = [], [], [], []
            for x in xs:
                vals = [number(r[metric]) for r in grs if r[first] == x]
                vals = [v for v in vals if v is not None]
                if not vals:
                    continue
                line_x.append(pos[x])
                mean.append(sum(vals) / len(vals))
                lo.append(min(vals))
                hi.append(max(vals))
            if not line_x:
                continue
            (ln,) = ax.plot(line_x, mean, '-', label=name)
            ax.fill_between(line_x, lo, hi, color=ln.get_color(), alpha=0.15)
            for r in grs:
                v = number(r[metric])
                if v is not None:
                    ax.plot(pos[r[first]], v, 'o' if r['outcome'] == 'completed' else 'x', color=ln.get_color(), ms=4)
        if not numeric:
            ax.set_xticks(range(len(xs)), xs)
        ax.set_xlabel(first)
        ax.set_ylabel(label)
        ax.set_title(f'{label} over {first} (o completed, x not)')
        ax.grid(alpha=0.3)
        if len(groups) > 1:
            ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(d, f'sweep_{metric}.png'), dpi=110)
        plt.close(fig)
        print(f'{d}/sweep_{metric}.png')


if __name__ == '__main__':
    main()
