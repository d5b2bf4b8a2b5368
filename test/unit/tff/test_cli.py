"""CLI tests of `visforce task check` and `visforce loop` (run by ctest as cli.tff)."""
from __future__ import annotations

import os
import re
import subprocess
import tempfile
import unittest
from pathlib import Path

BIN = os.environ.get("VISFORCE_BIN", "visforce")
PROGRAMS = Path(__file__).resolve().parent / "programs"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([BIN, *args], capture_output=True, text=True, encoding="utf-8",
                          timeout=60)


def values(stdout: str) -> dict[str, str]:
    out = {}
    for line in stdout.splitlines():
        key, _, value = line.partition(": ")
        out[key] = value
    return out


class TaskCheck(unittest.TestCase):
    def test_book_programs_print_their_normalised_form(self):
        tasks = sorted(PROGRAMS.glob("*.task"))
        self.assertGreaterEqual(len(tasks), 6)
        for task in tasks:
            with self.subTest(task=task.name):
                r = run("task", "check", str(task))
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertEqual(r.stderr, "")
                expected = task.with_suffix(".expected").read_text(encoding="utf-8")
                self.assertEqual(r.stdout, expected)

    def test_normalised_output_checks_again_to_itself(self):
        for task in sorted(PROGRAMS.glob("*.task")):
            with self.subTest(task=task.name), tempfile.TemporaryDirectory() as d:
                first = run("task", "check", "--ascii", str(task))
                self.assertEqual(first.returncode, 0)
                again_file = Path(d) / "again.task"
                again_file.write_text(first.stdout, encoding="utf-8")
                second = run("task", "check", "--ascii", str(again_file))
                self.assertEqual(second.returncode, 0, second.stderr)
                self.assertEqual(second.stdout, first.stdout)
                self.assertNotIn("θ", first.stdout)

    def test_one_line_per_direction(self):
        r = run("task", "check", str(PROGRAMS / "planar_contour_following.task"))
        self.assertIn("\n  x velocity 25 mm/s\n", r.stdout)
        directions = [l for l in r.stdout.splitlines()
                      if re.match(r"\s+(x|y|z|θx|θy|θz) ", l)]
        self.assertEqual(len(directions), 6)

    def test_malformed_program_names_file_line_and_column(self):
        with tempfile.TemporaryDirectory() as d:
            bad = Path(d) / "bad.task"
            bad.write_text("SUBTASK 1.7: {\ntask frame: fixed\ny: force 20 mm\n}\n",
                           encoding="utf-8")
            r = run("task", "check", str(bad))
            self.assertEqual(r.returncode, 2)
            self.assertEqual(r.stdout, "")
            self.assertRegex(r.stderr, rf"^{re.escape(str(bad))}:3:13: error: wrong unit 'mm'")
            self.assertIn("expected N", r.stderr)

    def test_missing_file_is_a_usage_error(self):
        r = run("task", "check", "/nonexistent/file.task")
        self.assertEqual(r.returncode, 2)
        self.assertIn("cannot read", r.stderr)

    def test_gain_beyond_the_stability_bound_is_warned(self):
        with tempfile.TemporaryDirectory() as d:
            f = Path(d) / "fast.task"
            f.write_text("TASK fast {\n  task frame: fixed\n  y: force 10 N gain 20/s\n"
                         "  θz: feature angle 0 rad gain 10/s\n}\n", encoding="utf-8")
            r = run("task", "check", str(f))
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertRegex(r.stderr, rf"{re.escape(str(f))}:3:3: warning: force gain 20/s of y "
                                       r"is at or beyond the stability bound 16.95/s")
            self.assertNotIn("θz", r.stderr)  # 10/s is below the vision bound 15.45/s
            # A slower vision loop (12.5 Hz) lowers the bound below 10/s.
            r = run("task", "check", "--vision-rate", "12.5", str(f))
            self.assertRegex(r.stderr, r":4:3: warning: vision gain 10/s of θz .* 7.725/s")


class Loop(unittest.TestCase):
    def test_vision_loop_book_numbers(self):
        v = values(run("loop", "vision", "--gain", "1").stdout)
        self.assertAlmostEqual(float(v["gain_margin"]), 15.45, delta=0.005)
        self.assertAlmostEqual(float(v["critical_gain"]), 3.70, delta=0.01)
        v5 = values(run("loop", "vision", "--gain", "5", "--rate", "25", "--delay", "2").stdout)
        self.assertAlmostEqual(float(v5["overshoot_pct"]), 4.0, delta=0.05)
        self.assertEqual(v5["stable"], "yes")
        self.assertEqual(len(v5["poles"].split()), 3)

    def test_force_loop_book_numbers(self):
        v = values(run("loop", "force", "--gain", "1").stdout)
        self.assertAlmostEqual(float(v["gain_margin"]), 16.9, delta=0.06)
        v5 = values(run("loop", "force", "--gain", "5", "--rate", "100", "--fc", "2.5",
                        "--delay", "1").stdout)
        self.assertAlmostEqual(float(v5["overshoot_pct"]), 8.0, delta=0.1)
        self.assertAlmostEqual(float(v5["critical_gain"]), 3.7, delta=0.05)
        self.assertEqual(len(v5["poles"].split()), 4)

    def test_unstable_gain(self):
        v = values(run("loop", "force", "--gain", "30").stdout)
        self.assertEqual(v["stable"], "no")
        self.assertEqual(v["overshoot_pct"], "inf")

    def test_bad_arguments_exit_2(self):
        for args in (["loop", "force", "--gain", "-1"], ["loop", "force", "--gain", "1", "--fc", "60"],
                     ["loop", "vision"], ["loop", "vision", "--gain", "1", "--delay", "99"],
                     ["loop"], ["loop", "vision", "--gain", "abc"]):
            with self.subTest(args=args):
                r = run(*args)
                self.assertEqual(r.returncode, 2, r.stdout)
                self.assertIn("error", r.stderr)


if __name__ == "__main__":
    unittest.main()
