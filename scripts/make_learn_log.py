#!/usr/bin/python3
"""Write an experiment log for `sdre learn` from a known linear system x' = A x + B u.

The samples are exact: x_{k+1} = Phi x_k + Gamma u_k with [Phi Gamma] from the matrix exponential
of [[A, B], [0, 0]] Ts (zero-order hold), u_k = -K0 x_k + e(t_k) held on [t_k, t_k+1), e a sum of
sinusoids per input channel. Three options make the log imperfect, as a real one is (each from its
own random stream, so that without them the log is the same bits as before they existed):
  --noise SIGMA   a sensor: the state logged and fed back is y_k = x_k + v_k, v_k ~ N(0, SIGMA^2 I)
                  (u_k = -K0 y_k + e(t_k) is the input really applied; x is the plant's state);
  --drop EVERY    a logger that loses rows: rows k = EVERY-1, 2 EVERY-1, ... (0-based samples) are
                  left out of LOG.csv (the experiment ran with them: the input changed there);
  --jitter F      a jittery clock: sample instants t_k = k Ts + d_k Ts, d_k ~ U(-F/2, F/2) (for k > 0),
                  stamped exactly, with [Phi Gamma] of each step's own length. Besides LOG.csv it writes LOG.toml with Q, R, K0 and B for
`sdre learn --config`, and, as comments, A and the LQR gain of (A, B, Q, R) computed here by
Kleinman's iteration (Lyapunov equations by Kronecker products), for checking what was learned.

Examples:
  scripts/make_learn_log.py --n 2 --m 1 --out examples/learn/random2.csv
  scripts/make_learn_log.py --n 6 --m 2 --rate 10000 --out /tmp/six.csv
  scripts/make_learn_log.py --amplitude 0 --out /tmp/no_exploration.csv   # sdre learn exits 1
  scripts/make_learn_log.py --noise 1e-5 --out /tmp/noisy.csv
  scripts/make_learn_log.py --drop 7 --out /tmp/dropped.csv                # sdre learn warns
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


def zoh(A, B, h):
    """[Phi Gamma] of x' = A x + B u over a step h with u held (exponential of [[A, B], [0, 0]] h)."""
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n] = A * h
    aug[:n, n:] = B * h
    E = expm(aug)
    return E[:n, :n], E[:n, n:]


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
    p.add_argument("--noise", type=float, default=0.0, help="sensor noise sigma on the logged, fed-back state")
    p.add_argument("--drop", type=int, default=0, help="leave out one row in EVERY (0: none)")
    p.add_argument("--jitter", type=float, default=0.0, help="sample instants off by U(-F/2, F/2) of the period")
    p.add_argument("--imperfection-seed", type=int, default=2, help="seed of the noise and jitter draws")
    p.add_argument("--out", required=True, help="LOG.csv (LOG.toml is written beside it)")
    a = p.parse_args()

    if a.noise < 0 or a.drop < 0 or a.drop == 1 or not 0 <= a.jitter < 1:
        p.error("--noise must be >= 0, --drop 0 or >= 2, --jitter in [0, 1)")
    rng = np.random.default_rng(a.seed)
    A, B, K0 = random_system(a.n, a.m, rng)
    Q, R = np.eye(a.n), np.eye(a.m)
    ts = 1.0 / a.rate
    freq = rng.uniform(-a.max_frequency, a.max_frequency, (a.m, a.frequencies))
    imperfect = np.random.default_rng(a.imperfection_seed)
    count = int(round(a.duration * a.rate)) + 1
    times = np.arange(count) * ts
    if a.jitter > 0:
        times[1:] += a.jitter * ts * (imperfect.random(count - 1) - 0.5)
    x = np.ones(a.n) / math.sqrt(a.n)
    step = None
    with open(a.out, "w") as f:
        f.write(",".join(["t"] + [f"x{i + 1}" for i in range(a.n)] + [f"u{c + 1}" for c in range(a.m)]) + "\n")
        for k in range(count):
            t = k * ts if a.jitter == 0 else times[k]
            y = x + a.noise * imperfect.standard_normal(a.n) if a.noise > 0 else x
            u = -K0 @ y + a.amplitude / a.frequencies * np.sin(freq * t).sum(axis=1)
            if not (a.drop and k % a.drop == a.drop - 1):
                f.write(",".join(repr(float(v)) for v in [t, *y, *u]) + "\n")
            h = ts if k + 1 == count else times[k + 1] - times[k]
            if step is None or a.jitter > 0:
                step = zoh(A, B, ts if a.jitter == 0 else h)
            x = step[0] @ x + step[1] @ u
    _, K_lqr = kleinman(A, B, Q, R, K0)
    toml = a.out[:-4] + ".toml" if a.out.endswith(".csv") else a.out + ".toml"
    with open(toml, "w") as f:
        extra = "".join(f" --{k} {v}" for k, v in (("noise", a.noise), ("drop", a.drop), ("jitter", a.jitter)) if v)
        f.write(f"# written by scripts/make_learn_log.py --n {a.n} --m {a.m} --rate {a.rate} --duration {a.duration} --seed {a.seed}{extra}\n")
        f.write(f"# true A (sdre learn never sees it): {rows(A)}\n")
        f.write(f"# LQR gain of (A, B, Q, R), by Kleinman's iteration: {rows(K_lqr)}\n")
        f.write(f"Q = {rows(Q)}\nR = {rows(R)}\nK0 = {rows(K0)}\nB = {rows(B)}\n")
        f.write('method = "model_free"\ninterval = 0.01\n')


if __name__ == "__main__":
    main()
