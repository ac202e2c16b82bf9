#!/usr/bin/python3
"""The replay's limit rule (tests/reproducers/README.md, "Limits") on made-up timings, and LIMITS
against the cases: every case has an idle CPU time within the contract.

Before issue 24 every case had one 5 s wall limit (with a CPU allowance up to 3x on a loaded
machine): a case at 4.4 s idle failed when load pushed its CPU time past 5 s, and a case that
became 8 times slower (0.5 s -> 4 s) still passed. Run: python3 tests/reproducers/limits_test.py
(ctest: Reproducers.LimitRule).
"""
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import replay_reproducers as rr  # noqa: E402


def verdict(name, idle, cpu, wall, rc=2):
    limits = rr.limits_of(name, idle)
    ok, line = rr.check(name, "sdre care " + name + ".json", [name + ".json"], rc, wall, limits, 1000,
                        "", name + ".json: A: not a matrix\n", None, cpu)
    return ok, line


class LimitRule(unittest.TestCase):
    def test_a_slow_case_on_a_loaded_machine_passes(self):
        # 4.4 s idle, 5.3 s CPU and 40 s wall at load: the old 5 s limit failed it.
        ok, line = verdict("care-slow-01", 4.4, 5.3, 40.0)
        self.assertTrue(ok, line)

    def test_a_threefold_slowdown_fails(self):
        ok, line = verdict("care-slow-01", 0.5, 4.0, 4.0)  # passed the old 5 s limit
        self.assertFalse(ok, line)
        self.assertIn("CPU 4.00 s > 1.5 s", line)

    def test_a_hang_stops_at_the_wall_limit(self):
        ok, line = verdict("care-hang-01", 0.03, 0.01, 30.5, rc=None)
        self.assertFalse(ok, line)

    def test_a_case_without_a_limit_fails(self):
        ok, line = verdict("care-crash-09", None, 0.01, 0.01)
        self.assertFalse(ok, line)
        self.assertIn("LIMITS", line)

    def test_an_idle_time_over_the_contract_fails(self):
        ok, line = verdict("care-slow-01", 5.5, 5.5, 5.5)
        self.assertFalse(ok, line)
        self.assertIn("contract", line)

    def test_every_case_has_a_limit_within_the_contract(self):
        idle = rr.read_limits(HERE)
        names = sorted(f[:-4] for f in os.listdir(HERE) if f.endswith(".cmd"))
        for name in names:
            self.assertIn(name, idle)
            self.assertIsNone(rr.limits_of(name, idle[name])[2], name)
        self.assertEqual(sorted(idle), names)  # no stale lines either


if __name__ == "__main__":
    unittest.main()
