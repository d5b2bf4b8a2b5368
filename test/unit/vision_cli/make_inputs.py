#!/usr/bin/env python3
"""Writes the inputs of the CLI tests (images with known geometry, calibration CSVs) into a
directory. Images are anti-aliased by 8x8 supersampling: dark object 40, background 200."""
import math
import os
import sys

import numpy as np

SS = 8


def render(w, h, inside):
    """inside(x, y) -> bool array, pixel (u, v) covers [u-1/2, u+1/2] x [v-1/2, v+1/2]."""
    img = np.zeros((h, w))
    offs = (np.arange(SS) + 0.5) / SS - 0.5
    ou, ov = np.meshgrid(offs, offs)
    u = np.arange(w)
    for v in range(h):
        X = u[:, None, None] + ou[None]
        Y = v + ov[None] + np.zeros_like(X)
        img[v] = inside(X, Y).mean(axis=(1, 2))
    g = 200.0 - img * 160.0
    return np.clip(np.round(g), 0, 255).astype(np.uint8)


def write_pgm(path, a, comment):
    with open(path, "wb") as f:
        f.write(f"P5\n# {comment}\n{a.shape[1]} {a.shape[0]}\n255\n".encode())
        f.write(a.tobytes())


def rotation(ax, ay, az):
    cx, sx, cy, sy, cz, sz = math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay), math.cos(az), math.sin(az)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def calib_csv(path, coplanar, seed):
    M = np.array([[-0.01923, 0.99979, -0.00634], [0.99981, 0.01928, 0.00173], [0.00185, -0.00630, -0.99997]])
    U, _, Vt = np.linalg.svd(M)
    R = U @ Vt
    T = np.array([51.178, -1.877, 218.613])
    f, cx, cy, mu = 6.146, 255.9, 256.0, 0.011
    P = np.array([500.0, 100.0, -50.0])
    rng = np.random.default_rng(seed)
    with open(path, "w") as out:
        out.write("# synthetic: camera of Appendix E.3, 0.1 px noise\n# point: 500,100,-50\n")
        out.write("x,y,z,alpha_x,alpha_y,alpha_z,u,v\n")
        for _ in range(100):
            u, v = rng.uniform(80, 430, 2)
            z = 220.0 if coplanar else rng.uniform(150, 300)
            a = np.array([0.0, 0.0, 0.3]) if coplanar else np.array([*rng.uniform(-0.15, 0.15, 2), rng.uniform(-0.5, 0.5)])
            Pt = np.array([(u - cx) * mu * z / f, (v - cy) * mu * z / f, z])
            Pee = R.T @ (Pt - T)
            Ra = rotation(*a)
            t = P - Ra @ Pee
            u += rng.normal(0, 0.1)
            v += rng.normal(0, 0.1)
            out.write(",".join(f"{x:.6f}" for x in (*t, *a, u, v)) + "\n")


def main():
    d = sys.argv[1]
    os.makedirs(d, exist_ok=True)
    th = math.radians(8.0)
    c = 63.5
    # Straight contour through image-plane (5.3, 0) at 8 deg: object where x < 5.3 - tan(8°)·y.
    write_pgm(f"{d}/contour_128.pgm",
              render(128, 128, lambda X, Y: (X - c) < 5.3 - math.tan(th) * (c - Y)), "contour x_p=5.3 theta=8deg")
    write_pgm(f"{d}/circle_256.pgm",
              render(256, 256, lambda X, Y: np.hypot(X - 140.3, Y - 120.7) < 15.0), "disc u=140.3 v=120.7 r=15")
    write_pgm(f"{d}/rect_256.pgm",
              render(256, 256, lambda X, Y: (np.abs(X - 127.5) < 60) & (np.abs(Y - 127.5) < 30)), "rectangle 120x60")
    # 90 degree corner at image-plane (1.7, -2.0): object x < 1.7 and y < -2.0 (left turn).
    write_pgm(f"{d}/corner_64x128.pgm",
              render(64, 128, lambda X, Y: ((X - 31.5) < 1.7) & ((63.5 - Y) < -2.0)), "corner at x_p=1.7 y_p=-2")
    write_pgm(f"{d}/arc_512.pgm",
              render(512, 512, lambda X, Y: np.hypot(X - 60.0, Y - 255.5) < 209.0), "disc u=60 v=255.5 r=209")
    calib_csv(f"{d}/calib.csv", False, 7)
    calib_csv(f"{d}/calib_coplanar.csv", True, 8)
    with open(f"{d}/bad.pgm", "wb") as f:
        f.write(b"P5\n12 12\n255\nxx")
    with open(f"{d}/bad_calib.csv", "w") as f:
        f.write("x,y,z,alpha_x,alpha_y,alpha_z,u,v\n1,2,3,4,5,6,7,eight\n")
    rng = np.random.default_rng(3)
    with open(f"{d}/circle_points.csv", "w") as f:
        f.write("x,y\n")
        for k in range(120):
            a = -0.6 + 1.2 * k / 119
            f.write(f"{150 * math.cos(a) + rng.normal(0, 0.02):.6f},{150 * math.sin(a) + rng.normal(0, 0.02):.6f}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
