#!/usr/bin/python3
"""The external CARE judge (tools/reference/care_judge.py) against answers whose verdict is known.

A stand-in `sdre` (a script written here) answers `sdre care --method M FILE` the way a broken
solver would, on the scalar problem a = b = q = r = 1, whose stabilizing solution is
p = 1 + sqrt(2) (2 p - p^2 + 1 = 0): the judge must fail (exit 1) an answer outside its error bound
(1e-6 here: the Hamiltonian's eigenvalues +-sqrt(2) are far from the axis) and an input error
(exit 2) on this valid problem, and pass (exit 0) the right answer, so that the test can fail both
ways. Run: python3 tests/peer/care_judge_test.py (ctest: ExternalCare.JudgeFailsBadAnswers).
"""
import json
import math
import os
import stat
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
JUDGE = os.path.join(ROOT, "tools", "reference", "care_judge.py")
# Debian's python3, which has python3-numpy and python3-mpmath (as ctest runs the judge).
PYTHON = "/usr/bin/python3"
P_TRUE = 1.0 + math.sqrt(2.0)

FAKE = """#!/usr/bin/python3
import json, sys
mode = {mode!r}
if mode == "input_error":
    sys.stderr.write(sys.argv[-1] + ": A: not a matrix\\n")
    sys.exit(2)
if mode == "crash":
    sys.exit(70)
p = {p!r}
print(json.dumps({{"status": "solved", "P": [[p]], "K": [[p]]}}))
"""


class JudgeTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.problem = os.path.join(self.dir.name, "scalar.json")
        with open(self.problem, "w") as f:
            json.dump({"A": [[1.0]], "B": [[1.0]], "Q": [[1.0]], "R": [[1.0]]}, f)

    def tearDown(self):
        self.dir.cleanup()

    def judge(self, mode, p=P_TRUE):
        fake = os.path.join(self.dir.name, "sdre")
        with open(fake, "w") as f:
            f.write(FAKE.format(mode=mode, p=p))
        os.chmod(fake, os.stat(fake).st_mode | stat.S_IXUSR)
        run = subprocess.run([PYTHON, JUDGE, fake, self.problem], capture_output=True, text=True,
                             timeout=120)
        return run.returncode, run.stdout + run.stderr

    def test_the_right_answer_passes(self):
        rc, out = self.judge("answer")
        self.assertEqual(rc, 0, out)
        self.assertIn("ok", out)

    def test_an_answer_outside_its_bound_fails(self):
        # 2x and 50x the bound 1e-6: "check" (a pass) before the bound was enforced.
        for factor in (2.0, 50.0):
            rc, out = self.judge("answer", P_TRUE * (1.0 + factor * 1e-6))
            self.assertEqual(rc, 1, out)
            self.assertIn("WRONG", out)

    def test_an_input_error_on_a_valid_problem_fails(self):
        rc, out = self.judge("input_error")
        self.assertEqual(rc, 1, out)
        self.assertIn("WRONG", out)

    def test_an_internal_error_fails(self):
        rc, out = self.judge("crash")
        self.assertEqual(rc, 1, out)
        self.assertIn("WRONG", out)


if __name__ == "__main__":
    unittest.main()
