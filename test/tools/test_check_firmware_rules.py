"""The firmware rules check must reject each forbidden construct and accept the real tree."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

SOURCE = Path(os.environ.get("VISFORCE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CHECK = SOURCE / "tools" / "scripts" / "check_firmware_rules.py"


def run_check(*paths):
    return subprocess.run([sys.executable, str(CHECK), *map(str, paths)], capture_output=True,
                          text=True)


class FirmwareRules(unittest.TestCase):
    def setUp(self):
        self.tmp = Path(tempfile.mkdtemp(prefix="vf_rules_"))

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def write(self, code, name="bad.cpp"):
        p = self.tmp / name
        p.write_text(code)
        return p

    def assertRejected(self, code, needle):
        r = run_check(self.write(code))
        self.assertEqual(r.returncode, 1, f"accepted:\n{code}\n{r.stdout}")
        self.assertIn(needle, r.stdout)
        self.assertRegex(r.stdout, r"bad\.cpp:\d+:\d+: error:")

    def test_the_real_firmware_tree_passes(self):
        r = run_check(SOURCE / "firmware", SOURCE / "hal" / "include", SOURCE / "hal" / "schunk",
                      SOURCE / "hal" / "kuka361")
        self.assertEqual(r.returncode, 0, r.stdout)

    def test_a_deliberate_new_int_in_a_copy_of_firmware_fails(self):
        tree = self.tmp / "firmware"
        shutil.copytree(SOURCE / "firmware", tree)
        victim = tree / "core" / "status.cpp"
        victim.write_text(victim.read_text() + "\nint* leak() { return new int(1); }\n")
        r = run_check(tree)
        self.assertEqual(r.returncode, 1)
        self.assertIn("status.cpp", r.stdout)
        self.assertIn("'new'", r.stdout)

    def test_a_deliberate_throw_in_a_copy_of_firmware_fails(self):
        tree = self.tmp / "firmware"
        shutil.copytree(SOURCE / "firmware", tree)
        victim = tree / "core" / "status.cpp"
        victim.write_text(victim.read_text() + "\nvoid boom() { throw 1; }\n")
        r = run_check(tree)
        self.assertEqual(r.returncode, 1)
        self.assertIn("'throw'", r.stdout)

    def test_each_forbidden_construct(self):
        cases = {
            "Eigen::Matrix<double, Eigen::Dynamic, 1> v;": "Eigen::Dynamic",
            "Eigen::MatrixXd m;": "dynamic-size Eigen type",
            "Eigen::VectorXd v;": "dynamic-size Eigen type",
            "int* p = new int;": "'new'",
            "void f(int* p) { delete p; }": "'delete'",
            "void* p = malloc(4);": "heap allocation call",
            "std::vector<int> v;": "standard library",
            "std::string s;": "standard library",
            "std::function<void()> f;": "standard library",
            "void f() { throw 1; }": "'throw'",
            "void f() { try { } catch (...) { } }": "'try'",
            "#include <pthread.h>": "header <pthread.h>",
            "#include <unistd.h>": "header <unistd.h>",
            "#include <sys/socket.h>": "header <sys/socket.h>",
            "#include <iostream>": "header <iostream>",
            "#include <thread>": "header <thread>",
            "auto t = std::chrono::steady_clock::now();": "wall clock",
            "int n = typeid(int).hash_code();": "RTTI",
        }
        for code, needle in cases.items():
            with self.subTest(code=code):
                self.assertRejected(code + "\n", needle)

    def test_comments_strings_and_identifiers_do_not_trip_it(self):
        ok = self.write(
            '// the newest frame; we never throw or use new here\n'
            '/* std::vector is banned */\n'
            'const char* msg = "new throw malloc(";\n'
            'int newest_value = 1; int renew = 2; int free_slots = 3;\n'
            'struct A { A(const A&) = delete; A& operator=(const A&) = delete; };\n'
            "constexpr int k = 1'000'000;\n", name="ok.cpp")
        r = run_check(ok)
        self.assertEqual(r.returncode, 0, r.stdout)

    def test_errors_name_line_and_column(self):
        p = self.write("int a;\n  int* b = new int;\n")
        r = run_check(p)
        self.assertIn("bad.cpp:2:12: error:", r.stdout)


if __name__ == "__main__":
    unittest.main()
