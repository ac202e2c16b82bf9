#!/usr/bin/python3
"""Replays the bad-input reproducers (tests/reproducers/NAME.cmd beside its input) against a
build's sdre and checks the contract of each kind (tests/reproducers/README.md):

  every case   no signal, exit 0, 1 or 2 (3 only for unwritable files, which none is), within
               its limit and 1 GiB of memory. The limit (tests/reproducers/README.md, "Limits")
               is on CPU time (user + sys, sdre's and gnuplot's), which a loaded machine does
               not stretch much: 3x the case's idle CPU time in DIR/LIMITS, at least 1 s, and
               for the two large CAREs their SB02MD-class limit; the wall time may be 10x that
               (at least 30 s), which only a hang (no CPU) or a machine loaded 10x over reaches.
               LIMITS itself must say every case is within the contract: idle CPU under 5 s,
               the large CAREs' idle CPU under their limit.
  crash        exit 2 with a one-line message
  exit3_*      not 3
  message_*    when it fails (exit 2): one line that names the input file (or the flag, for an
               error in a flag)
  bad_success  when it exits 0: every cost printed (table, --json, summary.json) is a number or
               inf, no result says regulated/ok with a cost that is not a finite number, and
               none says regulated with ||x_end|| above the default rule's ceiling of 1e4

Usage: replay_reproducers.py SDRE [DIR] [--peer TOOL] [--measure N] [--fixed | --only NAME...]
(--fixed: the names listed in DIR/FIXED, the cases ctest holds to their contract;
 --peer build/tools/sdre_care_peer_time: the large CAREs' limit becomes twice SLICOT SB02MD's wall
 time on the same input, measured just before on the same machine, instead of the fixed LIMIT_S;
 --measure N: run each case N times and print its least CPU time as a LIMITS line, checking
 nothing else: how LIMITS is made)
Prints one line per case and exits 1 when any case breaks its contract.
"""
import os
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import json

# Inputs too large to keep as text in the repository, made here byte for byte (the sha256 of
# each against the original is in tests/reproducers/README.md).
def big_scenario(n, controllers):
    """The "big_N" scenarios (scenario-hang-09: n = 500; scenario-hang-10, kept as text: n = 100):
    A with 1 - x_i^2 on every seventh diagonal entry and -1 on the others, 1 above the diagonal;
    B all ones, Q = I, R = 1, x0 all 0.5, t_final 10."""
    rows = []
    for i in range(n):
        r = ['"1 - x%d^2"' % (i + 1) if (j == i and i % 7 == 0) else "-1" if j == i else "1" if j == i + 1 else "0"
             for j in range(n)]
        rows.append("[" + ", ".join(r) + "]")
    q = ["[" + ", ".join("1" if j == i else "0" for j in range(n)) + "]" for i in range(n)]
    s = 'name = "big_%d"\n\n[model]\n' % n
    s += "states = [" + ", ".join('"x%d"' % (i + 1) for i in range(n)) + "]\n"
    s += 'inputs = ["u1"]\n'
    s += "A = [" + ", ".join(rows) + "]\n"
    s += "B = [" + ",\n     ".join("[1]" for _ in range(n)) + "]\n"
    s += "\n[cost]\nQ = [" + ", ".join(q) + "]\nR = [[1]]\n\n[simulation]\n"
    s += "x0 = [" + ", ".join("0.5" for _ in range(n)) + "]\nt_final = 10.0\n\n" + controllers
    return s.encode()


def banded_care(n, m):
    """The banded CAREs (care-hang-01 kept as text: n = 200, m = 5; care-hang-03: n = 500, m = 1;
    care-hang-02: n = 1000, m = 5): A pentadiagonal with A[r][c] = (((7 r + 13 c) mod 17) - 8) / 10
    for |r - c| <= 2, B[r][r mod m] = 1, Q = I, R = I, as Python's json.dumps writes them."""
    A = [[(((7 * r + 13 * c) % 17) - 8) / 10 if abs(r - c) <= 2 else 0.0 for c in range(n)] for r in range(n)]
    B = [[1.0 if c == r % m else 0.0 for c in range(m)] for r in range(n)]
    eye = lambda k: [[1.0 if r == c else 0.0 for c in range(k)] for r in range(k)]
    return json.dumps({"A": A, "B": B, "Q": eye(n), "R": eye(m)}).encode()


GENERATED = {
    "care-hang-02": ("care-hang-02.json", lambda: banded_care(1000, 5)),
    "care-hang-03": ("care-hang-03.json", lambda: banded_care(500, 1)),
    "care-crash-01": ("care-crash-01.json",
                      lambda: ('{"A": ' + "[" * 1000000 + "1" + "]" * 1000000 +
                               ', "B": [[1]], "Q": [[1]], "R": [[1]]}').encode()),
    "scenario-hang-09": ("scenario-hang-09.toml", lambda: big_scenario(500, "[controllers.sdre]\n")),
}

# n = 1000 and 500: "SB02MD-class time". Fixed: twice SB02MD's time here on an idle machine
# (29.8 s and about 5 s, 2026-12-17), rounded up; --peer measures it in the same run instead.
LIMIT_S = {"care-hang-02": 60.0, "care-hang-03": 30.0}
MEMORY_KIB = 1 << 20  # 1 GiB
ABSOLUTE_CEILING = 1e4  # the largest tolerance of the default rule for regulated (README)
CONTRACT_CPU_S = 5.0  # a small input's work on an idle machine: the fuzzer's "slow"
MARGIN = 3.0  # a case's CPU limit is MARGIN times its idle CPU time (LIMITS) ...
CPU_FLOOR_S = 1.0  # ... and at least this (below it, start-up and the page cache are the noise)
WALL_FACTOR = 10.0  # the wall time may be WALL_FACTOR times the CPU limit (a 2-core machine ran
WALL_FLOOR_S = 30.0  # cases at 8-20x their CPU time at load 25) and at least this: a hang uses no CPU


def read_limits(src_dir):
    """DIR/LIMITS: `NAME IDLE_CPU_SECONDS` a line ('#' starts a comment)."""
    out = {}
    with open(os.path.join(src_dir, "LIMITS")) as f:
        for line in f:
            words = line.split("#", 1)[0].split()
            if words:
                out[words[0]] = float(words[1])
    return out


def limits_of(name, idle):
    """(CPU limit, wall limit, what is wrong with the case's LIMITS entry or None)."""
    if idle is None:
        return CPU_FLOOR_S, WALL_FLOOR_S, "no idle CPU time in LIMITS"
    if name in LIMIT_S:
        cpu = PEER_LIMIT_S.get(name, LIMIT_S[name])
        contract = cpu
    else:
        cpu = max(CPU_FLOOR_S, MARGIN * idle)
        contract = CONTRACT_CPU_S
    why = None if idle <= contract else "idle CPU %.2f s (LIMITS) is over the contract's %.0f s" % (idle, contract)
    return cpu, max(WALL_FLOOR_S, WALL_FACTOR * cpu), why


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (4 * MEMORY_KIB * 1024, 4 * MEMORY_KIB * 1024))


def run_case(sdre, src_dir, name, idle=None, measure=False):
    cmd = open(os.path.join(src_dir, name + ".cmd")).read().strip()
    work = tempfile.mkdtemp(prefix="sdre-repro-")
    try:
        inputs = [f for f in os.listdir(src_dir) if f.startswith(name + ".") and not f.endswith(".cmd")]
        inputs = [f for f in inputs if f not in ("stdout", "stderr")]
        for f in inputs:
            shutil.copy(os.path.join(src_dir, f), work)
        if name in GENERATED and GENERATED[name][0] not in inputs:
            with open(os.path.join(work, GENERATED[name][0]), "wb") as g:
                g.write(GENERATED[name][1]())
            inputs.append(GENERATED[name][0])
        outdir = os.path.join(work, "out")
        os.mkdir(outdir)
        argv = shlex.split(cmd)
        assert argv[0] == "sdre", cmd
        argv = [sdre] + [a.replace("OUTDIR", outdir) for a in argv[1:]]
        cpu_limit, wall_limit, bad_entry = limits_of(name, idle)
        if measure:  # LIMITS in the making: no limit yet but the hang's
            cpu_limit, wall_limit, bad_entry = 600.0, 1800.0, None
        start = time.monotonic()
        with open(os.path.join(work, "stdout"), "w+b") as fo, open(os.path.join(work, "stderr"), "w+b") as fe:
            p = subprocess.Popen(argv, cwd=work, stdout=fo, stderr=fe, preexec_fn=limit_memory)
            deadline = start + wall_limit
            status, rss, cpu = None, 0, 0.0
            while True:  # wait4: this child's own peak memory and CPU time (with gnuplot's)
                pid, st, usage = os.wait4(p.pid, os.WNOHANG)
                if pid == p.pid:
                    status, rss, cpu = st, usage.ru_maxrss, usage.ru_utime + usage.ru_stime
                    break
                if time.monotonic() > deadline:
                    p.kill()
                    _, _, usage = os.wait4(p.pid, 0)
                    rss, cpu = usage.ru_maxrss, usage.ru_utime + usage.ru_stime
                    break
                time.sleep(0.005)
            seconds = time.monotonic() - start
            p.returncode = None if status is None else os.waitstatus_to_exitcode(status)
            fo.seek(0)
            fe.seek(0)
            rc, out, err = p.returncode, fo.read().decode(errors="replace"), fe.read().decode(errors="replace")
        summary = None
        path = os.path.join(outdir, "summary.json")
        if os.path.exists(path):
            try:
                summary = json.load(open(path))
            except ValueError:
                summary = "unreadable"
        if measure:
            return cpu
        return check(name, cmd, inputs, rc, seconds, (cpu_limit, wall_limit, bad_entry), rss, out, err, summary, cpu)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def check(name, cmd, inputs, rc, seconds, limits, rss_kib, out, err, summary, cpu):
    kind = name.split("-")[1]
    lines = [l for l in err.splitlines() if l.strip()]
    cpu_limit, wall_limit, bad_entry = limits
    problems = [bad_entry] if bad_entry else []
    if rc is None:
        problems.append("no answer in %.0f s" % seconds)
    elif rc < 0:
        problems.append("killed by signal %d" % -rc)
    elif rc not in (0, 1, 2):
        problems.append("exit %d" % rc)
    # The input's work is its CPU time; a loaded machine stretches the wall, which is held only
    # to WALL_FACTOR times the CPU limit (a hang uses no CPU and runs into it).
    if cpu > cpu_limit:
        problems.append("CPU %.2f s > %.1f s" % (cpu, cpu_limit))
    if rc is not None and seconds > wall_limit:
        problems.append("wall %.1f s > %.0f s" % (seconds, wall_limit))
    if rss_kib > MEMORY_KIB:
        problems.append("%d MiB > 1 GiB" % (rss_kib // 1024))
    if kind == "crash" and rc not in (None, 2):
        problems.append("exit %s, not 2" % rc)
    if rc == 2:
        if len(lines) != 1:
            problems.append("%d lines on stderr" % len(lines))
        files = [f for f in inputs if f in cmd]
        about_a_flag = lines and lines[0].split(": ", 2)[-1].startswith("-")  # "sdre: error: --out: ..."
        if files and lines and not about_a_flag and not any(f in lines[0] for f in files):
            problems.append("message does not name " + files[0])
    if kind == "bad_success" and rc == 0:
        # Exit 0 is kept only when what is printed is what happened: every cost in the table (or
        # in summary.json / the --json output) is a number or inf, and no run says regulated with
        # a cost that is not a finite number. (Whether a finished run "could have succeeded" was
        # judged case by case: tests/reproducers/README.md.)
        if summary is None and out.lstrip().startswith("{"):
            try:
                summary = json.loads(out)
            except ValueError:
                summary = "unreadable"
        if summary == "unreadable":
            problems.append("summary.json is not JSON")
        results = summary.get("results", []) if isinstance(summary, dict) else []
        for r in results:
            cost = r.get("cost_trapz", r.get("cost"))
            ok = r.get("status") in ("regulated", "ok")
            if ok and not (isinstance(cost, (int, float)) and abs(cost) < float("inf")):
                problems.append("%s says %s with cost %s" % (r.get("approach"), r.get("status"), cost))
            # "regulated" is small in absolute terms too: at the default rule the tolerance is at
            # most regulation_tolerance x regulation_scale_max = 1e-2 x 1e6 (README, the rule).
            x_end = [v for v in r.get("x_end", []) if isinstance(v, (int, float))]
            if r.get("status") == "regulated" and sum(v * v for v in x_end) ** 0.5 > ABSOLUTE_CEILING:
                problems.append("%s says regulated at ||x_end|| = %.3g" % (r.get("approach"),
                                                                           sum(v * v for v in x_end) ** 0.5))
        names = {r.get("controller", r.get("approach")) for r in results} | {"sdre", "irl_sdre", "uncontrolled"}
        for line in out.splitlines():
            words = line.split()
            if len(words) >= 3 and words[0] in names:
                for word in words[1:3]:
                    try:
                        float(word)
                    except ValueError:
                        if word not in ("inf", "-inf", "n/a"):
                            problems.append("%s: cost column %r is not a number" % (words[0], word))
        if ("nan" in out.lower() or " inf" in out.lower()) and "regulated" in out and summary is None:
            problems.append("success printed with non-numbers")
    first = lines[0][:110] if lines else ""
    verdict = "ok" if not problems else "FAIL: " + "; ".join(problems)
    return not problems, "%-34s rc=%-4s %6.2fs wall %6.2fs CPU (limit %5.1f) %5d MiB  %s  | %s" % (
        name, rc, seconds, cpu, cpu_limit, rss_kib // 1024, verdict, first)


PEER_LIMIT_S = {}


def peer_seconds(tool, src_dir, name):
    """SB02MD's wall time on the case's input (sdre_care_peer_time --sb02md-only)."""
    work = tempfile.mkdtemp(prefix="sdre-peer-")
    try:
        path = os.path.join(work, "problem.json")
        if name in GENERATED:
            with open(path, "wb") as g:
                g.write(GENERATED[name][1]())
        else:
            shutil.copy(os.path.join(src_dir, name + ".json"), path)
        out = subprocess.run([tool, "--sb02md-only", path], capture_output=True, text=True, check=True).stdout
        return float(out.split("SB02MD wall ")[1].split()[0])
    finally:
        shutil.rmtree(work)


def main():
    args = sys.argv[1:]
    if not args or args[0].startswith("-"):
        print(__doc__)
        return 2
    sdre = os.path.abspath(args[0])
    src = os.path.abspath(args[1]) if len(args) > 1 and not args[1].startswith("--") else os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "tests", "reproducers")
    only = args[args.index("--only") + 1:] if "--only" in args else None
    if only and ("--peer" in only or "--measure" in only):
        raise SystemExit("--peer and --measure go before --only")
    if "--fixed" in args:  # the cases that keep their contract today: the regression test
        only = open(os.path.join(src, "FIXED")).read().split()
    names = sorted(f[:-4] for f in os.listdir(src) if f.endswith(".cmd"))
    if only:
        names = [n for n in names if n in only]
    if "--peer" in args:
        tool = os.path.abspath(args[args.index("--peer") + 1])
        for n in names:
            if n in LIMIT_S:
                PEER_LIMIT_S[n] = 2.0 * peer_seconds(tool, src, n)
                print("%-34s SB02MD %.2f s wall here: limit %.2f s" % (n, PEER_LIMIT_S[n] / 2, PEER_LIMIT_S[n]),
                      flush=True)
    if "--measure" in args:
        runs = int(args[args.index("--measure") + 1])
        for n in names:
            print("%-34s %.2f" % (n, min(run_case(sdre, src, n, measure=True) for _ in range(runs))), flush=True)
        return 0
    idle = read_limits(src)
    failed = 0
    for n in names:
        ok, line = run_case(sdre, src, n, idle.get(n))
        failed += not ok
        print(line, flush=True)
    print("%d of %d reproducers keep their contract" % (len(names) - failed, len(names)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
