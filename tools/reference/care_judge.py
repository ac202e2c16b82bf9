#!/usr/bin/python3
"""Judges `sdre care` with every method on CARE problems against a reference in 40-digit arithmetic.

  python3 tools/reference/care_judge.py build/sdre [--max-n N] DIR_OR_FILE...

Each problem is an `sdre care` JSON file {"A", "B", "Q", "R"} (files ending .expected.json or
.full.json are skipped). The reference is computed from the problem's doubles taken exactly, with
mpmath at 40 digits and nothing of sdre's: the Hamiltonian H = [A, -G; -Q, -A'], G = B R^-1 B', its
eigenvalues, and, when none lies on the imaginary axis, the stable invariant subspace from its
eigenvectors, X = U21 U11^-1. The reference says:

  none      an eigenvalue of H on the axis (|Re| <= 1e-30 ||H||_F) or U11 singular (rcond below
            1e-30): no stabilizing solution of this problem
  boundary  an eigenvalue within 1e-10 ||H||_F of the axis: the stabilizing solution, if any, is
            ill-conditioned to the level of double rounding; refusing and solving are both honest
  X         the stabilizing solution, valid when its own 40-digit residual is below 1e-25
  unknown   the eigenvectors do not give a valid X (a defective stable eigenvalue)

and each method's answer is judged as:

  ok            solved, stabilizing (every eigenvalue of A - G P, in 40 digits, in the open left
                half-plane) and within its error bound of X (relative, Frobenius: 1e-6, or 1e3 u
                over the Hamiltonian's relative distance to the axis when that is larger), or
                refused where the reference is none or boundary
  WRONG         solved where the reference is none, not stabilizing, or outside the error bound
                of X; an input error (exit 2), or any exit but 0, 1 and 2, on a valid problem
  WRONG-REFUSAL refused where the reference has a valid X and no boundary eigenvalue
  check         the reference is unknown (no valid X): printed with its numbers for a reader to
                judge

Prints one line per problem and method and a count per verdict; exit 1 when any WRONG or
WRONG-REFUSAL. Needs python3-mpmath and NumPy. Above n = 40 the reference is formed in double
precision (reference_float), and says so.
"""
import json
import os
import subprocess
import sys

import mpmath as mp

from mp_hamiltonian import hamiltonian

mp.mp.dps = 40
METHODS = ["auto", "schur", "closed_form", "newton", "pencil"]


def mat(rows):
    return mp.matrix([[mp.mpf(float(v)) for v in r] for r in rows])


def fro(M):
    return mp.sqrt(sum(abs(M[i, j]) ** 2 for i in range(M.rows) for j in range(M.cols)))


def reference(A, B, Q, R):
    n = A.rows
    G = B * mp.inverse(R) * B.T
    H = hamiltonian(A, G, Q)
    hn = fro(H)
    ev, V = mp.eig(H)
    dist = min(abs(mp.re(e)) for e in ev) / hn
    out = {"G": G, "axis": float(dist)}
    if dist <= mp.mpf("1e-30"):
        out["kind"] = "none"
        out["why"] = "eigenvalue of H on the axis"
        return out
    stable = [k for k, e in enumerate(ev) if mp.re(e) < 0]
    if len(stable) != n:
        out["kind"] = "unknown"
        out["why"] = "%d stable eigenvalues of %d" % (len(stable), n)
        return out
    U11 = mp.matrix(n, n)
    U21 = mp.matrix(n, n)
    for c, k in enumerate(stable):
        col = V[:, k]
        nrm = mp.sqrt(sum(abs(col[i]) ** 2 for i in range(2 * n)))
        for i in range(n):
            U11[i, c] = col[i] / nrm
            U21[i, c] = col[n + i] / nrm
    s = mp.svd_c(U11, compute_uv=False)
    rcond = min(s) / max(s)
    out["rcond"] = float(rcond)
    if rcond < mp.mpf("1e-30"):
        out["kind"] = "none"
        out["why"] = "U11 singular (rcond %.1e)" % float(rcond)
        return out
    X = U21 * mp.inverse(U11)
    X = mp.matrix([[mp.re(X[i, j] + X[j, i]) / 2 for j in range(n)] for i in range(n)])
    res = residual(A, G, Q, X)
    out["residual"] = float(res)
    if res > mp.mpf("1e-25"):
        out["kind"] = "unknown"
        out["why"] = "eigenvector X has residual %.1e" % float(res)
        return out
    out["X"] = X
    out["kind"] = "boundary" if dist <= mp.mpf("1e-10") else "X"
    return out


def reference_float(d):
    """Above n = 40 (mpmath's eigensolver is too slow): the same construction in double precision
    with NumPy's eigenvectors, then Newton-Kleinman steps whose Lyapunov equations are solved
    through the closed loop's eigenvectors, while the 40-digit residual of X keeps falling; judged
    with the same rules, the residual threshold 1e-25 replaced by 1e-13."""
    import numpy as np
    A, B, Q, R = (np.array(d[k], dtype=float) for k in "ABQR")
    n = A.shape[0]
    G = B @ np.linalg.solve(R, B.T)
    H = np.block([[A, -G], [-Q, -A.T]])
    ev, V = np.linalg.eig(H)
    hn = np.linalg.norm(H)
    dist = float(np.min(np.abs(ev.real)) / hn)
    out = {"G": mat(G.tolist()), "axis": dist}
    stable = np.nonzero(ev.real < 0)[0]
    if len(stable) != n:
        out["kind"], out["why"] = "unknown", "%d stable eigenvalues of %d (double precision)" % (len(stable), n)
        return out
    U = V[:, stable]
    X = np.real(U[n:] @ np.linalg.inv(U[:n]))
    X = 0.5 * (X + X.T)
    mA, mQ = mat(A.tolist()), mat(Q.tolist())
    best = residual(mA, out["G"], mQ, mat(X.tolist()))
    for _ in range(4):
        F = A - G @ X
        lam, W = np.linalg.eig(F)
        C = Q + X @ G @ X
        Y = -(W.T @ C @ W) / (lam[:, None] + lam[None, :])
        Wi = np.linalg.inv(W)
        Xn = np.real(Wi.T @ Y @ Wi)
        Xn = 0.5 * (Xn + Xn.T)
        r = residual(mA, out["G"], mQ, mat(Xn.tolist()))
        if not r < best:
            break
        X, best = Xn, r
    out["residual"] = float(best)
    if best > mp.mpf("1e-13"):
        out["kind"], out["why"] = "unknown", "double-precision X has residual %.1e" % float(best)
        return out
    out["X"] = mat(X.tolist())
    out["kind"] = "boundary" if dist <= 1e-10 else "X"
    out["why"] = "double-precision reference"
    return out


def residual(A, G, Q, P):
    AtP = A.T * P
    PGP = P * G * P
    Rm = AtP + AtP.T - PGP + Q
    den = 2 * fro(AtP) + fro(PGP) + fro(Q)
    return fro(Rm) / den if den > 0 else fro(Rm)


def judge_solved(A, Q, ref, P):
    G = ref["G"]
    Acl = A - G * P
    ev = mp.eig(Acl, left=False, right=False)
    ev = ev[0] if ev and isinstance(ev[0], (list, tuple)) else ev
    abscissa = max(mp.re(e) for e in ev)
    res = residual(A, G, Q, P)
    fe = None
    if "X" in ref:
        fe = float(fro(P - ref["X"]) / max(fro(ref["X"]), mp.mpf("1e-300")))
    nums = "abscissa %.3g, residual %.2g" % (float(abscissa), float(res))
    if fe is not None:
        nums += ", forward error %.2g" % fe
    if ref["kind"] == "none":
        return "WRONG", nums + " (no stabilizing solution exists: %s)" % ref["why"]
    if not abscissa < 0:
        return "WRONG", nums + " (not stabilizing)"
    if fe is None:
        return "check", nums
    # The forward error a backward-stable solver may have: about u over the Hamiltonian's relative
    # distance to the axis (the stable subspace's sensitivity), and 1e-6 at least.
    bound = max(1e-6, 1e3 * 2.2e-16 / max(ref["axis"], 1e-300))
    if fe <= bound:
        return "ok", nums + ("" if bound == 1e-6 else " (within %.1g for its distance to the axis)" % bound)
    return "WRONG", nums + " (outside the error bound %.1g)" % bound


def invalid(d):
    """Why the problem is not a CARE sdre accepts (sizes, symmetry, R > 0), or None."""
    import numpy as np
    try:
        A, B, Q, R = (np.array(d[k], dtype=float, ndmin=2) for k in "ABQR")
    except (KeyError, ValueError) as e:
        return "unreadable: %s" % e
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or Q.shape != (n, n) or R.shape != (B.shape[1], B.shape[1]):
        return "sizes A %s, B %s, Q %s, R %s" % (A.shape, B.shape, Q.shape, R.shape)
    if not (np.array_equal(Q, Q.T) and np.array_equal(R, R.T)):
        return "Q or R not symmetric"
    try:
        np.linalg.cholesky(R)
    except np.linalg.LinAlgError:
        return "R not positive definite"
    return None


def run(sdre, path, method):
    """(the JSON answer, its status), or (None, why) for an input error (exit 2) or any other
    failure to answer (a signal, an exit but 0, 1 (not solved: a status) and 2, output that is not
    JSON)."""
    p = subprocess.run([sdre, "care", "--method", method, path], capture_output=True, text=True, timeout=600)
    first = (p.stderr.strip().splitlines() or [""])[0]
    if p.returncode == 2:
        return None, "input error: " + first
    if p.returncode not in (0, 1):
        return None, "exit %d: %s" % (p.returncode, first)
    try:
        out = json.loads(p.stdout)
    except ValueError:
        return None, "exit %d without a JSON answer" % p.returncode
    return out, out.get("status")


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        return 2
    sdre = os.path.abspath(sys.argv[1])
    args = sys.argv[2:]
    max_n = None
    if "--max-n" in args:
        i = args.index("--max-n")
        max_n = int(args[i + 1])
        del args[i:i + 2]
    files = []
    for a in args:
        if os.path.isdir(a):
            files += sorted(os.path.join(a, f) for f in os.listdir(a) if f.endswith(".json"))
        else:
            files.append(a)
    files = [f for f in files if not f.endswith(".expected.json") and not f.endswith(".full.json")]
    counts = {}
    bad = 0
    for f in files:
        d = json.load(open(f))
        name = os.path.basename(f)
        why = invalid(d)
        if why:
            print("%-34s invalid input: %s" % (name, why), flush=True)
            for m in METHODS:
                out, status = run(sdre, f, m)
                verdict = "ok" if out is None and status.startswith("input error") else "WRONG"
                counts[verdict] = counts.get(verdict, 0) + 1
                bad += verdict != "ok"
                print("    %-12s %-13s %s" % (m, verdict, status if out is None else "accepted: " + status), flush=True)
            continue
        A, B, Q, R = mat(d["A"]), mat(d["B"]), mat(d["Q"]), mat(d["R"])
        if max_n is not None and A.rows > max_n:
            print("%-34s n = %d: not judged (--max-n %d)" % (name, A.rows, max_n), flush=True)
            continue
        ref = reference(A, B, Q, R) if A.rows <= 40 else reference_float(d)
        print("%-34s n = %d, m = %d: reference %s (axis distance %.2g%s)" % (
            name, A.rows, B.cols, ref["kind"], ref["axis"], ", " + ref["why"] if "why" in ref else ""), flush=True)
        for m in METHODS:
            out, status = run(sdre, f, m)
            if out is None:  # a valid problem: refusing it as input, or not answering, is wrong
                verdict, nums = "WRONG", status
            elif status == "solved":
                verdict, nums = judge_solved(A, Q, ref, mat(out["P"]))
                if out.get("warning"):
                    nums += "; warned: " + out["warning"][:60]
            else:
                msg = out.get("message", "")[:150]
                if ref["kind"] == "X":
                    verdict, nums = "WRONG-REFUSAL", "%s: %s" % (status, msg)
                elif ref["kind"] in ("none", "boundary"):
                    verdict, nums = "ok", "%s: %s" % (status, msg)
                else:
                    verdict, nums = "check", "%s: %s" % (status, msg)
            counts[verdict] = counts.get(verdict, 0) + 1
            bad += verdict in ("WRONG", "WRONG-REFUSAL")
            print("    %-12s %-13s %s" % (m, verdict, nums), flush=True)
    print("verdicts: " + ", ".join("%s %d" % kv for kv in sorted(counts.items())))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
