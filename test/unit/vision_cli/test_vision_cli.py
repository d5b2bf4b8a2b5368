#!/usr/bin/env python3
"""Runs `visforce vision`, `visforce contour-fit` and `visforce calib hand-eye` on the inputs
of make_inputs.py and checks their `key: value` output and exit codes."""
import math
import os
import subprocess
import tempfile
import unittest

BIN = os.environ["VISFORCE_BIN"]
DATA = os.environ["VISFORCE_CLI_DATA"]


def run(*args):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=120)
    values = {}
    for line in p.stdout.splitlines():
        if ": " in line and not line.startswith("point:"):
            k, v = line.split(": ", 1)
            values[k] = v
    return p.returncode, values, p.stdout, p.stderr


def f(values, key):
    return float(values[key])


class VisionCli(unittest.TestCase):
    def test_contour(self):
        rc, v, out, _ = run("vision", "contour", f"{DATA}/contour_128.pgm", "--points")
        self.assertEqual(rc, 0, out)
        self.assertEqual(v["status"], "ok")
        self.assertEqual(v["n_found"], "9")
        self.assertAlmostEqual(f(v, "x_p"), 5.3, delta=0.05)
        self.assertAlmostEqual(f(v, "theta_deg"), 8.0, delta=0.2)
        self.assertEqual(out.count("point: "), 9)

    def test_contour_book_subpixel_and_ols(self):
        rc, v, out, _ = run("vision", "contour", f"{DATA}/contour_128.pgm", "--subpixel", "zero-crossing", "--ols",
                            "--lines", "11")
        self.assertEqual(rc, 0, out)
        self.assertEqual(v["n_found"], "11")
        self.assertAlmostEqual(f(v, "x_p"), 5.3, delta=0.15)

    def test_contour_without_edge_fails_with_status(self):
        rc, v, out, _ = run("vision", "contour", f"{DATA}/contour_128.pgm", "--polarity", "falling")
        self.assertEqual(rc, 1, out)
        self.assertEqual(v["status"], "no_start_point")

    def test_relarea(self):
        rc, v, out, _ = run("vision", "relarea", f"{DATA}/contour_128.pgm")
        self.assertEqual(rc, 0, out)
        self.assertAlmostEqual(f(v, "x_p"), 5.3, delta=0.5)
        self.assertAlmostEqual(f(v, "theta_deg"), 8.0, delta=0.5)
        self.assertEqual(v["point_symmetric"], "yes")

    def test_relarea_rectangle(self):
        rc, v, out, _ = run("vision", "relarea", f"{DATA}/rect_256.pgm", "--side", "below", "--window", "0,128,256,64",
                            "--rectangle")
        self.assertNotEqual(rc, 2, out)
        rc, v, out, _ = run("vision", "relarea", f"{DATA}/rect_256.pgm", "--rectangle")
        # The whole-image contour measure is meaningless for a rectangle, but the features are not.
        self.assertIn("w_p", v, out)
        self.assertAlmostEqual(f(v, "w_p"), 120.0, delta=0.2)
        self.assertAlmostEqual(f(v, "h_p"), 60.0, delta=0.2)
        self.assertEqual(v["xs_ra"], "0")

    def test_centroid(self):
        rc, v, out, _ = run("vision", "centroid", f"{DATA}/circle_256.pgm")
        self.assertEqual(rc, 0, out)
        self.assertAlmostEqual(f(v, "u"), 140.3, delta=0.05)
        self.assertAlmostEqual(f(v, "v"), 120.7, delta=0.05)
        self.assertAlmostEqual(f(v, "width"), 30, delta=1)

    def test_corner(self):
        rc, v, out, _ = run("vision", "corner", f"{DATA}/corner_64x128.pgm", "--previous", "1.7,-20,0")
        self.assertEqual(rc, 0, out)
        self.assertEqual(v["status"], "corner", out)
        self.assertAlmostEqual(f(v, "delta_theta_deg"), 90.0, delta=2.0)
        self.assertAlmostEqual(f(v, "corner_x_p"), 1.7, delta=0.5)
        self.assertAlmostEqual(f(v, "corner_y_p"), -2.0, delta=0.5)

    def test_bad_arguments_and_files_exit_2(self):
        for args in (["vision", "contour", f"{DATA}/bad.pgm"],
                     ["vision", "contour", f"{DATA}/missing.pgm"],
                     ["vision", "contour", f"{DATA}/contour_128.pgm", "--lines", "99"],
                     ["vision", "relarea", f"{DATA}/contour_128.pgm", "--side", "up"],
                     ["vision", "relarea", f"{DATA}/contour_128.pgm", "--window", "100,100,64,64"],
                     ["vision", "corner", f"{DATA}/corner_64x128.pgm", "--previous", "1,2"],
                     ["vision", "frobnicate", f"{DATA}/contour_128.pgm"],
                     ["calib", "hand-eye", f"{DATA}/bad_calib.csv"],
                     ["calib", "hand-eye", f"{DATA}/calib.csv", "--point", "1,2"],
                     ["contour-fit", "--points", f"{DATA}/calib.csv"],
                     ["contour-fit", "--image", f"{DATA}/bad.pgm"],
                     ["contour-fit", "--points", f"{DATA}/circle_points.csv", "--models", "bogus"]):
            rc, _, out, err = run(*args)
            self.assertEqual(rc, 2, f"{args}: {out} {err}")
            self.assertIn("error", err, args)


class CalibCli(unittest.TestCase):
    def test_hand_eye_recovers_e3(self):
        rc, v, out, err = run("calib", "hand-eye", f"{DATA}/calib.csv")
        self.assertEqual(rc, 0, out + err)
        self.assertIn("vision_sensor_frame :", out)
        self.assertIn("*****", out)
        self.assertAlmostEqual(float(out.split("f = ")[1].split()[0]), 6.146, delta=0.06)
        t = out.split("T = [\n")[1].split("]")[0].split()
        for got, want in zip(map(float, t), (51.178, -1.877, 218.613)):
            self.assertAlmostEqual(got, want, delta=1.0)
        self.assertLess(f(v, "rms_px"), 0.15)
        # The point on the command line overrides the file's.
        rc2, v2, out2, _ = run("calib", "hand-eye", f"{DATA}/calib.csv", "--point", "500,100,-50", "--fixed-centre",
                            "--centre", "255.9,256.0")
        self.assertEqual(rc2, 0)
        self.assertIn("c_x = 255.9", out2)

    def test_degenerate_pose_set_is_rejected(self):
        rc, _, out, err = run("calib", "hand-eye", f"{DATA}/calib_coplanar.csv")
        self.assertEqual(rc, 1, out)
        self.assertIn("degenerate", err)


class ContourFitCli(unittest.TestCase):
    def test_circle_points_and_plot(self):
        with tempfile.TemporaryDirectory() as d:
            rc, v, out, err = run("contour-fit", "--points", f"{DATA}/circle_points.csv", "--circle", "0,0,150",
                                  "--out", d, "--plot")
            self.assertEqual(rc, 0, out + err)
            self.assertLess(f(v, "tangent.kappa_rel_rms"), 0.05)
            self.assertGreater(f(v, "natural_spline.kappa_rel_rms"), 5 * f(v, "tangent.kappa_rel_rms"))
            self.assertTrue(os.path.getsize(f"{d}/contour_fit.png") > 10000)
            with open(f"{d}/profiles.csv") as fh:
                header = fh.readline().strip()
                self.assertEqual(header, "model,index,s,x,y,theta,kappa,valid")
                self.assertEqual(sum(1 for _ in fh), 9 * 120)

    def test_image_arc_209(self):
        rc, v, out, err = run("contour-fit", "--image", f"{DATA}/arc_512.pgm", "--rows", "90,420",
                              "--circle", f"{60 - 255.5},0,209", "--models", "tangent,param_cubic,param_hermite_spline")
        self.assertEqual(rc, 0, out + err)
        self.assertLess(f(v, "tangent.kappa_rel_rms"), 0.03)
        self.assertAlmostEqual(f(v, "tangent.kappa_mean"), 1 / 209, delta=0.03 / 209)
        self.assertGreater(f(v, "param_hermite_spline.kappa_rel_rms"), 0.5)


if __name__ == "__main__":
    unittest.main(verbosity=2)
