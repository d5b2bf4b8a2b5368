#!/usr/bin/env python3
"""Plots the profiles written by `visforce contour-fit --out DIR`: contour position, tangent
angle and curvature against arc length for every model (the layout of Fig. 3.32 / B.7)."""
import argparse
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("profiles", help="profiles.csv")
    ap.add_argument("png", help="output image")
    ap.add_argument("--kappa-true", type=float, default=None, help="true curvature to draw")
    args = ap.parse_args()
    data = defaultdict(lambda: defaultdict(list))
    with open(args.profiles, newline="") as f:
        for row in csv.DictReader(f):
            if row["valid"] != "1":
                continue
            d = data[row["model"]]
            for k in ("s", "x", "y", "theta", "kappa"):
                d[k].append(float(row[k]))
    if not data:
        print("plot_contour_fit: no valid samples", file=sys.stderr)
        return 1
    fig, axes = plt.subplots(3, 1, figsize=(9, 11))
    for name, d in data.items():
        axes[0].plot(d["x"], d["y"], label=name, lw=1)
        axes[1].plot(d["s"], d["theta"], label=name, lw=1)
        axes[2].plot(d["s"], d["kappa"], label=name, lw=1)
    axes[0].set_xlabel("x")
    axes[0].set_ylabel("y")
    axes[0].set_title("contour")
    axes[0].axis("equal")
    axes[1].set_xlabel("arc length s")
    axes[1].set_ylabel("tangent angle (rad)")
    axes[2].set_xlabel("arc length s")
    axes[2].set_ylabel("curvature")
    if args.kappa_true is not None:
        axes[2].axhline(args.kappa_true, color="k", ls="--", lw=1, label="true")
        span = 4 * abs(args.kappa_true)
        axes[2].set_ylim(args.kappa_true - span, args.kappa_true + span)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[2].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(args.png, dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
