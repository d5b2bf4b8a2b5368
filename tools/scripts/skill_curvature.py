#!/usr/bin/python3
"""Appendix C (Fig. C.1/C.2): the curvature computed from the logged path against the true
curvature of the constant-curvature plate E.2.

  skill_curvature.py RUN_DIR [RUN_DIR ...] [--m 15,11,9,5] [--plot FILE.png] [--check]
                     [--origin 900,-150 --yaw 135 --r-t 12.5]

RUN_DIR is a `visforce-emu run` output of host_emu/scenarios/constant_curved.toml. For every
logged entry (path.csv: the corrected offset contour, i.e. the tool-centre path, with its arc
length), κ is the least-squares slope of the unwrapped tangent angle θ over s of m entries
centred on it (3.21)/(6.19) — the same fit the firmware runs at the matched entry, which is in
vision.csv (column kappa, the run's own m). The truth is the plate's tool-centre path: straight
100, arc R 50 +60°, straight 50, arc R 100 −120°, straight 50, arc R 200 +60°, straight 100
(host_emu/plant/workpieces.cpp), offset by the tool radius (left arcs: R + r_t, right: R − r_t).

On each constant-curvature stretch, away from its ends by the fit's half window plus 3 mm, the
mean computed κ is compared with the truth; --check fails (exit 1) when an arc's mean is off by
more than 5 % for m >= 9 in the first RUN_DIR.
"""
import argparse
import csv
import math
import os
import sys

import numpy as np

SEGMENTS = [('line', 100.0, 0.0), ('arc', 50.0, 60.0), ('line', 50.0, 0.0), ('arc', 100.0, -120.0),
            ('line', 50.0, 0.0), ('arc', 200.0, 60.0), ('line', 100.0, 0.0)]


def true_tool_path(r_t, step=0.05):
    """Dense samples of the tool-centre path in wp: x, y, curvature, segment index, edge s."""
    pts = []
    p = np.array([0.0, 0.0])
    h = 0.0
    s_edge = 0.0
    for k, (kind, a, b) in enumerate(SEGMENTS):
        if kind == 'line':
            n = int(a / step)
            for i in range(n):
                t = np.array([math.cos(h), math.sin(h)])
                q = p + t * (i * step)
                nr = np.array([t[1], -t[0]])  # right of travel: the tool's side
                pts.append((*(q + r_t * nr), 0.0, k, s_edge + i * step))
            p = p + np.array([math.cos(h), math.sin(h)]) * a
            s_edge += a
        else:
            R, turn = a, math.radians(b)
            sg = 1.0 if turn > 0 else -1.0
            c = p + sg * R * np.array([-math.sin(h), math.cos(h)])  # centre on the turning side
            length = R * abs(turn)
            n = int(length / step)
            kappa = sg / (R + sg * r_t)  # left: R + r_t, right: R - r_t
            for i in range(n):
                hh = h + sg * (i * step) / R
                q = c - sg * R * np.array([-math.sin(hh), math.cos(hh)])
                t = np.array([math.cos(hh), math.sin(hh)])
                nr = np.array([t[1], -t[0]])
                pts.append((*(q + r_t * nr), kappa, k, s_edge + i * step))
            h += turn
            p = c - sg * R * np.array([-math.sin(h), math.cos(h)])
            s_edge += length
    return np.array(pts)


def read(run):
    P = list(csv.DictReader(open(os.path.join(run, 'path.csv'))))
    V = list(csv.DictReader(open(os.path.join(run, 'vision.csv'))))
    return P, V


def fit_kappa(s, th, m):
    h = (m - 1) // 2
    out = np.full(len(s), np.nan)
    for i in range(h, len(s) - h):
        S = s[i - h:i + h + 1]
        T = th[i - h:i + h + 1]
        out[i] = np.polyfit(S, T, 1)[0]
    return out


def analyse(run, ms, origin, yaw, r_t):
    P, V = read(run)
    xy = np.array([[float(r['x_mm']), float(r['y_mm'])] for r in P])
    s = np.array([float(r['s_mm']) for r in P])
    th = np.unwrap(np.array([float(r['theta_rad']) for r in P]))
    c, sn = math.cos(-math.radians(yaw)), math.sin(-math.radians(yaw))
    d = xy - np.array(origin)
    wp = np.stack([c * d[:, 0] - sn * d[:, 1], sn * d[:, 0] + c * d[:, 1]], axis=1)
    truth = true_tool_path(r_t)
    idx = np.array([np.argmin((truth[:, 0] - p[0]) ** 2 + (truth[:, 1] - p[1]) ** 2) for p in wp])
    dist = np.hypot(truth[idx, 0] - wp[:, 0], truth[idx, 1] - wp[:, 1])
    k_true = truth[idx, 2]
    seg = truth[idx, 3].astype(int)
    s_edge = truth[idx, 4]
    fits = {m: fit_kappa(s, th, m) for m in ms}
    # The firmware's own κ at the match (vision.csv), against the edge position of the match.
    kv = [(float(v['t_exp_s']), float(v['kappa'])) for v in V if v['kappa'] not in ('', None) and v['matched'] not in ('', '-1')]
    return dict(s=s, s_edge=s_edge, k_true=k_true, seg=seg, fits=fits, dist=dist, kv=kv)


def stretch_table(a, ms, spacing):
    rows = []
    for k, (kind, L, turn) in enumerate(SEGMENTS):
        sel_all = a['seg'] == k
        if not sel_all.any():
            continue
        lo, hi = a['s_edge'][sel_all].min(), a['s_edge'][sel_all].max()
        for m in ms:
            margin = 0.5 * (m - 1) * spacing + 3.0
            sel = sel_all & (a['s_edge'] > lo + margin) & (a['s_edge'] < hi - margin) & ~np.isnan(a['fits'][m])
            if sel.sum() < 3:
                continue
            kt = a['k_true'][sel][0]
            km = a['fits'][m][sel]
            rel = abs(km.mean() - kt) / abs(kt) if kt != 0 else None
            rows.append((k, kind, L, turn, m, kt, km.mean(), km.std(), np.abs(km - kt).max(), rel, int(sel.sum())))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('runs', nargs='+')
    ap.add_argument('--m', default='15,11,9,5')
    ap.add_argument('--plot')
    ap.add_argument('--check', action='store_true')
    ap.add_argument('--origin', default='900,-150')
    ap.add_argument('--yaw', type=float, default=135.0)
    ap.add_argument('--r-t', type=float, default=12.5)
    a = ap.parse_args()
    ms = [int(x) for x in a.m.split(',')]
    origin = [float(x) for x in a.origin.split(',')]
    results = [analyse(r, ms, origin, a.yaw, a.r_t) for r in a.runs]
    failed = False
    for run, res in zip(a.runs, results):
        spacing = float(np.median(np.diff(res['s'])))
        print(f'{run}: {len(res["s"])} logged entries, spacing {spacing:.2f} mm, '
              f'max distance of the log from the true tool path {res["dist"].max():.2f} mm')
        print(f'  {"stretch":<22} {"m":>3} {"true 1/mm":>10} {"mean":>10} {"std":>9} {"max|err|":>9} {"mean err":>9} {"n":>4}')
        for (k, kind, L, turn, m, kt, km, sd, mx, rel, n) in stretch_table(res, ms, spacing):
            name = f'{k}: {kind} ' + (f'R{L:.0f} {turn:+.0f}°' if kind == 'arc' else f'{L:.0f} mm')
            rels = f'{100 * rel:8.1f}%' if rel is not None else '        -'
            print(f'  {name:<22} {m:3d} {kt:10.5f} {km:10.5f} {sd:9.5f} {mx:9.5f} {rels} {n:4d}')
            if run == a.runs[0] and kind == 'arc' and m >= 9 and rel is not None and rel > 0.05:
                failed = True
    if a.plot:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        n = len(a.runs)
        fig, axes = plt.subplots(n, 1, figsize=(10, 3.2 * n + 1), squeeze=False)
        for ax, run, res in zip(axes[:, 0], a.runs, results):
            order = np.argsort(res['s_edge'])
            ax.plot(res['s_edge'][order], res['k_true'][order], 'k-', lw=2, label='true (tool-centre path)')
            for m in ms:
                ax.plot(res['s_edge'][order], res['fits'][m][order], lw=1, label=f'm = {m}')
            ax.set_xlabel('arc length along the edge (mm)')
            ax.set_ylabel('curvature (1/mm)')
            ax.set_title(os.path.basename(os.path.normpath(run)))
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8, ncol=5)
        fig.tight_layout()
        fig.savefig(a.plot, dpi=110)
        print('plot:', a.plot)
    if a.check and failed:
        print('FAIL: an arc is off by more than 5 % for m >= 9')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
