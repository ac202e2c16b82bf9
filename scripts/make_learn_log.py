#!/usr/bin/python3
"""Write an experiment log for `sdre learn` from a known linear system x' = A x + B u.

The samples are exact: x_{k+1} = Phi x_k + Gamma u_k with [Phi Gamma] from the matrix exponential
of [[A, B], [0, 0]] Ts (zero-order hold), u_k = -K0 x_k + e(t_k) held on [t_k, t_k+1), e a sum of
sinusoids per input channel. Besides LOG.csv it writes LOG.toml with Q, R, K0 and B for
`sdre learn --config`, and, as comments, A and the LQR gain of (A, B, Q, R) computed here by
Kleinman's iteration (Lyapunov equations by Kronecker products), for checking what was learned.

Examples:
  scripts/make_learn_log.py --n 2 --m 1 --out examples/learn/random2.csv
  scripts/make_learn_log.py --n 6 --m 2 --rate 10000 --out /tmp/six.csv
  scripts/make_learn_log.py --amplitude 0 --out /tmp/no_exploration.csv   # sdre learn exits 1
"""
import argparse
import math

import numpy as np


def expm(M):
    """Matrix exponential by scaling and squaring of a Taylor series (small, well-scaled M)."""
    norm = np.linalg.norm(M, 1)
    s = max(0, int(math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0)
    X = M / (2.0 ** s)
    E = np.eye(M.shape[0])
    term = np.eye(M.shape[0])
    for k in range(1, 30):
        term = term @ X / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def lyapunov(Ak, C):
    """X with Ak' X + X Ak + C = 0."""
    n = Ak.shape[0]
    I = np.eye(n)
    L = np.kron(I, Ak.T) + np.kron(Ak.T, I)
    return np.linalg.solve(L, -C.reshape(-1, order="F")).reshape(n, n, order="F")


def kleinman(A, B, Q, R, K0, iterations=60):
    K = K0.copy()
    for _ in range(iterations):
        P = lyapunov(A - B @ K, Q + K.T @ R @ K)
        P = 0.5 * (P + P.T)
        K = np.linalg.solve(R, B.T @ P)
    return P, K


def random_system(n, m, rng):
    """Open-loop unstable A = Acl + B K0 with Acl stable (abscissa -1): K0 stabilizes A."""
    while True:
        B = rng.standard_normal((n, m))
        K0 = rng.standard_normal((m, n))
        Acl = rng.standard_normal((n, n))
        Acl -= (np.linalg.eigvals(Acl).real.max() + 1.0) * np.eye(n)
        A = Acl + B @ K0
        if np.linalg.eigvals(A).real.max() > 0.1:
            return A, B, K0


def rows(M):
    return "[" + ", ".join("[" + ", ".join(repr(float(v)) for v in r) + "]" for r in M) + "]"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int, default=2, help="states")
    p.add_argument("--m", type=int, default=1, help="inputs")
    p.add_argument("--rate", type=float, default=1000.0, help="samples per second")
    p.add_argument("--duration", type=float, default=4.0, help="seconds")
    p.add_argument("--amplitude", type=float, default=1.0, help="peak of the exploration per channel (0: none)")
    p.add_argument("--frequencies", type=int, default=40, help="sinusoids per channel")
    p.add_argument("--max-frequency", type=float, default=20.0, help="rad/s; frequencies from U(-w, w)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", required=True, help="LOG.csv (LOG.toml is written beside it)")
    a = p.parse_args()

    rng = np.random.default_rng(a.seed)
    A, B, K0 = random_system(a.n, a.m, rng)
    Q, R = np.eye(a.n), np.eye(a.m)
    ts = 1.0 / a.rate
    aug = np.zeros((a.n + a.m, a.n + a.m))
    aug[: a.n, : a.n] = A * ts
    aug[: a.n, a.n:] = B * ts
    E = expm(aug)
    Phi, Gamma = E[: a.n, : a.n], E[: a.n, a.n:]
    freq = rng.uniform(-a.max_frequency, a.max_frequency, (a.m, a.frequencies))
    x = np.ones(a.n) / math.sqrt(a.n)
    count = int(round(a.duration * a.rate)) + 1
    with open(a.out, "w") as f:
        f.write(",".join(["t"] + [f"x{i + 1}" for i in range(a.n)] + [f"u{c + 1}" for c in range(a.m)]) + "\n")
        for k in range(count):
            t = k * ts
            u = -K0 @ x + a.amplitude / a.frequencies * np.sin(freq * t).sum(axis=1)
            f.write(",".join(repr(float(v)) for v in [t, *x, *u]) + "\n")
            x = Phi @ x + Gamma @ u
    _, K_lqr = kleinman(A, B, Q, R, K0)
    toml = a.out[:-4] + ".toml" if a.out.endswith(".csv") else a.out + ".toml"
    with open(toml, "w") as f:
        f.write(f"# written by scripts/make_learn_log.py --n {a.n} --m {a.m} --rate {a.rate} --duration {a.duration} --seed {a.seed}\n")
        f.write(f"# true A (sdre learn never sees it): {rows(A)}\n")
        f.write(f"# LQR gain of (A, B, Q, R), by Kleinman's iteration: {rows(K_lqr)}\n")
        f.write(f"Q = {rows(Q)}\nR = {rows(R)}\nK0 = {rows(K0)}\nB = {rows(B)}\n")
        f.write('method = "model_free"\ninterval = 0.01\n')


if __name__ == "__main__":
    main()
