"""tools/scripts/callgrind_budget.py: the per-step arithmetic, pass, fail, skip and update.

A fake `valgrind` (a small script) writes a callgrind output file whose total is
    start-up + n * per-step
for the driver's iteration count n, so the expected per-step count is known exactly.
"""
import json
import os
import stat
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SOURCE = Path(os.environ.get("VISFORCE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCRIPT = SOURCE / "tools" / "scripts" / "callgrind_budget.py"

FAKE_VALGRIND = """#!/usr/bin/env python3
import sys
out = next(a.split("=", 1)[1] for a in sys.argv if a.startswith("--callgrind-out-file="))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
per_step, n = int(args[1]), int(args[2])
status = int(args[3]) if len(args) > 3 else 0
with open(out, "w") as f:
    f.write("events: Ir\\nsummary: %d\\ntotals: %d\\n" % (123456 + per_step * n, 123456 + per_step * n))
sys.exit(status)
"""


class CallgrindBudget(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="vf_cg_"))
        self.valgrind = self.tmp / "valgrind"
        self.valgrind.write_text(FAKE_VALGRIND)
        self.valgrind.chmod(self.valgrind.stat().st_mode | stat.S_IEXEC)
        self.budgets = self.tmp / "budgets.json"
        self.budgets.write_text(json.dumps({"rule": "x", "steps": {
            "step": {"what": "a step", "measured": 900, "budget": 1000, "date": "2026-01-01"}}}))

    def tearDown(self):
        for p in sorted(self.tmp.rglob("*"), reverse=True):
            p.unlink() if p.is_file() else p.rmdir()
        self.tmp.rmdir()

    def run_budget(self, per_step, *extra, step="step", status=0, valgrind=None):
        cmd = [sys.executable, str(SCRIPT), "--budgets", str(self.budgets), "--step", step,
               "--iterations", "50", "--valgrind", str(valgrind or self.valgrind), *extra, "--",
               "driver", str(per_step), "{n}", str(status)]
        return subprocess.run(cmd, capture_output=True, text=True)

    def test_under_budget_passes_and_prints_measured_over_budget(self):
        r = self.run_budget(987)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("step: 987 / 1 000 instructions per step (99 % of budget)", r.stdout)

    def test_exactly_at_budget_passes(self):
        self.assertEqual(self.run_budget(1000).returncode, 0)

    def test_over_budget_fails_and_says_by_how_much(self):
        r = self.run_budget(1001)
        self.assertEqual(r.returncode, 1)
        self.assertIn("OVER its instruction budget by 1", r.stderr)

    def test_start_up_cost_cancels_out(self):
        # 123456 instructions of start-up would be 2469 per step at N = 50 if not subtracted.
        r = self.run_budget(10)
        self.assertIn("step: 10 / 1 000", r.stdout)
        self.assertIn("consider --update", r.stdout)

    def test_a_failing_driver_fails(self):
        r = self.run_budget(10, status=3)
        self.assertEqual(r.returncode, 1)
        self.assertIn("command failed with status 3", r.stderr)

    def test_missing_valgrind_skips_with_77(self):
        r = self.run_budget(10, valgrind=self.tmp / "no-such-valgrind")
        self.assertEqual(r.returncode, 77)
        self.assertIn("SKIPPED:", r.stdout)

    def test_unknown_step_is_an_error(self):
        self.assertEqual(self.run_budget(10, step="other").returncode, 2)

    def test_update_records_measurement_and_sets_budget_to_125_percent(self):
        r = self.run_budget(1234, "--update", step="new_step")
        self.assertEqual(r.returncode, 0, r.stderr)
        d = json.loads(self.budgets.read_text())
        self.assertEqual(d["rule"], "x")
        e = d["steps"]["new_step"]
        self.assertEqual(e["measured"], 1234)
        self.assertEqual(e["budget"], 1550)  # 1542.5 rounded up to three significant digits
        self.assertRegex(e["date"], r"^\d{4}-\d\d-\d\d$")
        self.assertEqual(d["steps"]["step"]["budget"], 1000)

    def test_the_checked_in_budgets_follow_the_rule(self):
        sys.path.insert(0, str(SCRIPT.parent))
        try:
            import callgrind_budget
        finally:
            sys.path.pop(0)
        d = json.loads((SOURCE / "test" / "timing" / "instruction_budgets.json").read_text())
        self.assertGreater(len(d["steps"]), 10)
        for name, e in d["steps"].items():
            with self.subTest(step=name):
                self.assertEqual(e["budget"], callgrind_budget.budget_for(e["measured"]))
                self.assertTrue(e["what"])


if __name__ == "__main__":
    unittest.main()
