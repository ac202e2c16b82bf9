#!/usr/bin/python3
"""How `sdre learn`'s gain degrades with an imperfect log: sensor noise, dropped rows, clock jitter.

For each setting, logs of one known system are written by scripts/make_learn_log.py (several
noise/jitter seeds), learned by `sdre learn --json` with both methods, and compared with the LQR
gain of the true (A, B, Q, R) that the script writes into LOG.toml (Kleinman's iteration on the
true A, computed in the script, independent of sdre). Prints one Markdown table per experiment:
the median and the largest relative error ||K - K_lqr||_F / ||K_lqr||_F over the seeds, and how
many runs failed (exit 1: a learner status that is not usable).

Example (the tables of docs/learning.md, "Noise, irregular sampling and the choice of method"):
  scripts/learn_sensitivity.py --sdre build/sdre
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
TAG = "# LQR gain of (A, B, Q, R), by Kleinman's iteration: "


def lqr_gain(toml):
    for line in toml.read_text().splitlines():
        if line.startswith(TAG):
            return np.array(json.loads(line[len(TAG):]))
    raise SystemExit(f"{toml}: no LQR gain comment (not written by make_learn_log.py?)")


def one(sdre, work, log_args, method, learn_args=()):
    """(relative K error or None when the learner failed, number of irregular-sampling warnings)."""
    csv = work / "log.csv"
    subprocess.run([sys.executable, str(HERE / "make_learn_log.py"), *log_args, "--out", str(csv)], check=True)
    p = subprocess.run([sdre, "learn", str(csv), "--config", str(work / "log.toml"), "--method", method, "--json",
                        *learn_args], capture_output=True, text=True)
    if p.returncode == 2:
        raise SystemExit(f"sdre learn refused the log: {p.stderr.strip()}")
    out = json.loads(p.stdout)
    K, ref = out["K"], lqr_gain(work / "log.toml")
    err = None if K is None else float(np.linalg.norm(np.array(K) - ref) / np.linalg.norm(ref))
    return err, len(out.get("warnings", []))


def table(sdre, work, title, option, values, seeds, base, learn_option=None):
    """One row per value of `option` (a make_learn_log.py option, or with learn_option set, an
    `sdre learn` option at the fixed log options `base`)."""
    print(f"\n{title}\n")
    print(f"| {learn_option or option} | model_free median | model_free max | model_free failed "
          "| known_b median | known_b max | known_b failed | warned |")
    print("|---|---|---|---|---|---|---|---|")
    for v in values:
        cells, warned = [], 0
        for method in ("model_free", "known_b"):
            errs, failed = [], 0
            for seed in seeds:
                log_args = [*base, "--imperfection-seed", str(seed)]
                learn_args = []
                if learn_option:
                    learn_args = [f"--{learn_option}", str(v)]
                else:
                    log_args += [f"--{option}", str(v)]
                err, warnings = one(sdre, work, log_args, method, learn_args)
                warned += warnings > 0
                if err is None:
                    failed += 1
                else:
                    errs.append(err)
            cells += [f"{statistics.median(errs):.2g}" if errs else "-", f"{max(errs):.2g}" if errs else "-",
                      f"{failed}/{len(seeds)}"]
        print(f"| {v:g} | " + " | ".join(cells) + f" | {warned}/{2 * len(seeds)} |")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sdre", default="build/sdre", help="the sdre tool")
    p.add_argument("--seeds", type=int, default=5, help="noise / jitter seeds per setting")
    p.add_argument("--system", default="--n 2 --m 1 --seed 1", help="make_learn_log.py's system options")
    a = p.parse_args()
    base = a.system.split()
    seeds = range(1, a.seeds + 1)
    with tempfile.TemporaryDirectory() as d:
        work = pathlib.Path(d)
        print(f"system: make_learn_log.py {a.system} (1 kHz, 4 s, interval 0.01 s); "
              f"errors over {a.seeds} seeds")
        table(a.sdre, work, "Sensor noise (sigma, on the logged and fed-back state)", "noise",
              [0, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3], seeds, base)
        table(a.sdre, work, "Dropped rows (one row in EVERY left out; 0: none)", "drop", [0, 100, 20, 7, 3], [1], base)
        for sigma in (1e-5, 1e-4):
            table(a.sdre, work, f"The interval at sensor noise sigma = {sigma:g} (`sdre learn --interval`)", "noise",
                  [0.01, 0.02, 0.05, 0.1, 0.2], seeds, [*base, "--noise", str(sigma)], learn_option="interval")
        table(a.sdre, work, "Clock jitter (sample instants off by U(-F/2, F/2) of the period, stamped exactly)",
              "jitter", [0, 1e-4, 1e-3, 1e-2, 1e-1], seeds, base)


if __name__ == "__main__":
    main()
