#!/usr/bin/env python3
"""CAREX example 20 (n = 421, m = 211) as text, and an independent reference for its solution.

The data are those SciPy tests solve_continuous_are with (scipy/linalg/tests/data/carex_20_data.npz,
"Carex examples taken from P. Benner, A. J. Laub, V. Mehrmann: A Collection of Benchmark Examples for
the Numerical Solution of Algebraic Riccati Equations I: Continuous-Time Case, Tech. Report SPC 95_22,
TU Chemnitz-Zwickau, 1995", marked there as a known failure for its residual accuracy). A is stable,
Q = Q' >= 0, R = I.

  python3 tools/reference/carex20.py data NPZ > tests/data/carex20.txt
  python3 tools/reference/carex20.py reference tests/data/carex20.txt > tests/data/carex20_reference.txt

`data` writes the matrices exactly (shortest round-trip decimal of every double) in runs: a line
"row col count value" (0-based) stands for `count` equal entries from (row, col) along the row;
entries not listed are 0. The matrices have 23,415 + 421 + 841 nonzeros in 3,149 runs.

`reference` solves the CARE by Newton-Kleinman from K0 = 0 (A is stable, so K0 stabilizes), with
every Lyapunov equation solved through the eigen decomposition of the closed loop, in coordinates
balanced by a diagonal similarity of A (NumPy only; no Schur form, no Hamiltonian, nothing of
sdre's). It prints invariants of P that a test compares: trace, Frobenius norm, largest eigenvalue,
||K||_F with K = R^-1 B' P, and the relative residual of the reference itself.
"""
import sys

import numpy as np


def write_data(npz):
    d = np.load(npz)
    A, B, Q, R = (np.asarray(d[k], dtype=float) for k in "ABQR")
    assert np.array_equal(R, np.eye(R.shape[0])), "R is expected to be the identity"
    print("# CAREX example 20 (Benner, Laub & Mehrmann 1995), as SciPy's carex_20_data.npz holds it;")
    print("# written by tools/reference/carex20.py. Per matrix: 'NAME rows cols runs', then runs")
    print("# 'row col count value' (0-based; count equal entries along the row); unlisted entries are 0.")
    for name, M in (("A", A), ("B", B), ("Q", Q), ("R", R)):
        runs = []
        for i in range(M.shape[0]):
            row = M[i]
            j = 0
            while j < M.shape[1]:
                if row[j] == 0.0:
                    j += 1
                    continue
                k = j
                while k + 1 < M.shape[1] and row[k + 1] == row[j]:
                    k += 1
                runs.append(f"{i} {j} {k - j + 1} {float(row[j])!r}")
                j = k + 1
        print(f"{name} {M.shape[0]} {M.shape[1]} {len(runs)}")
        print("\n".join(runs))


def read_data(path):
    mats = {}
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    pos = 0
    while pos < len(lines):
        name, r, c, count = lines[pos].split()
        M = np.zeros((int(r), int(c)))
        for l in lines[pos + 1:pos + 1 + int(count)]:
            i, j, k, v = l.split()
            M[int(i), int(j):int(j) + int(k)] = float(v)
        mats[name] = M
        pos += 1 + int(count)
    return mats["A"], mats["B"], mats["Q"], mats["R"]


def balance(A):
    """Diagonal T (powers of two) with T^-1 A T of smaller Frobenius norm (Parlett & Reinsch)."""
    M = A.copy()
    t = np.ones(A.shape[0])
    for _ in range(200):
        changed = False
        for i in range(M.shape[0]):
            c2 = M[:, i] @ M[:, i] - M[i, i] ** 2
            r2 = M[i, :] @ M[i, :] - M[i, i] ** 2
            if not (c2 > 0 and r2 > 0):
                continue
            k = int(round(0.25 * np.log2(r2 / c2)))
            f = 2.0 ** k
            if k == 0 or not (r2 / f / f + c2 * f * f < 0.95 * (r2 + c2)):
                continue
            M[i, :] /= f
            M[:, i] *= f
            t[i] *= f
            changed = True
        if not changed:
            break
    return t


def lyapunov(F, C):
    """X with F'X + XF + C = 0 for a diagonalizable Hurwitz F."""
    lam, V = np.linalg.eig(F)
    Y = -(V.T @ C @ V) / (lam[:, None] + lam[None, :])
    Vi = np.linalg.inv(V)
    X = (Vi.T @ Y @ Vi).real
    return 0.5 * (X + X.T)


def residual(A, G, Q, P):
    res = A.T @ P + P @ A - P @ G @ P + Q
    den = 2 * np.linalg.norm(A.T @ P) + np.linalg.norm(P @ G @ P) + np.linalg.norm(Q)
    return np.linalg.norm(res) / den


def reference(path):
    A, B, Q, R = read_data(path)
    t = balance(A)
    # T = diag(t): Ab = T^-1 A T, Bb = T^-1 B, Qb = T Q T, Pb = T P T.
    Ab = A * t[None, :] / t[:, None]
    Bb = B / t[:, None]
    Qb = Q * t[:, None] * t[None, :]
    Gb = Bb @ np.linalg.solve(R, Bb.T)
    P = np.zeros_like(A)
    # Quadratic convergence, then steps at the rounding floor of the eigenvector solves: stop when
    # a step no longer halves the previous one.
    previous = np.inf
    for it in range(100):
        F = Ab - Gb @ P
        P_new = lyapunov(F, Qb + P @ Gb @ P)
        step = np.linalg.norm(P_new - P) / max(np.linalg.norm(P_new), 1e-300)
        P = P_new
        if step < 1e-15 or (it > 5 and step > 0.5 * previous):
            break
        previous = step
    P = P / t[:, None] / t[None, :]
    P = 0.5 * (P + P.T)
    G = B @ np.linalg.solve(R, B.T)
    K = np.linalg.solve(R, B.T @ P)
    ev = np.linalg.eigvalsh(P)
    print("# Independent reference for CAREX example 20 (tools/reference/carex20.py reference):")
    print(f"# Newton-Kleinman from K0 = 0, {it + 1} iterations, last relative step {step:.3e}")
    print(f"trace {np.trace(P):.17g}")
    print(f"frobenius {np.linalg.norm(P):.17g}")
    print(f"eigenvalue_max {ev[-1]:.17g}")
    print(f"eigenvalue_min {ev[0]:.17g}")
    print(f"gain_frobenius {np.linalg.norm(K):.17g}")
    print(f"closed_loop_abscissa {np.linalg.eigvals(A - B @ K).real.max():.17g}")
    print(f"relative_residual {residual(A, G, Q, P):.3e}")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("data", "reference"):
        sys.exit(__doc__)
    (write_data if sys.argv[1] == "data" else reference)(sys.argv[2])
