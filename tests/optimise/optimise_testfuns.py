"""Standard test functions with known optima, shifted and rotated (helpers for the optimiser tests).

Each is a picklable callable ``f(x) -> float`` on a box ``bounds``; ``xopt`` is the minimiser and
the minimum is 0.
"""

from __future__ import annotations

import numpy as np


def rotation(n: int, seed: int) -> np.ndarray:
    """A random orthogonal matrix, shape (n, n) (QR of a Gaussian matrix, signs fixed)."""
    q, r = np.linalg.qr(np.random.default_rng(seed).standard_normal((n, n)))
    return q * np.sign(np.diag(r))


class Ellipsoid:
    """f(x) = sum_i cond^(i/(n-1)) z_i^2, z = R (x - xopt): a rotated, shifted ellipsoid."""

    def __init__(self, n: int, cond: float = 1e6, seed: int = 0, rotate: bool = True):
        rng = np.random.default_rng(1000 + seed)
        self.bounds = [(-5.0, 5.0)] * n
        self.xopt = rng.uniform(-3.0, 3.0, n)
        self.R = rotation(n, seed) if rotate else np.eye(n)
        self.w = cond ** (np.arange(n) / max(n - 1, 1))

    def __call__(self, x):
        z = self.R @ (np.asarray(x) - self.xopt)
        return float(self.w @ z**2)


class Rosenbrock:
    """Rosenbrock's valley shifted so that the minimum 0 lies at ``xopt`` (not the box centre)."""

    def __init__(self, n: int, seed: int = 0):
        rng = np.random.default_rng(2000 + seed)
        self.bounds = [(-5.0, 5.0)] * n
        self.xopt = rng.uniform(-2.0, 2.0, n)

    def __call__(self, x):
        z = np.asarray(x) - self.xopt + 1.0
        return float(np.sum(100.0 * (z[1:] - z[:-1] ** 2) ** 2 + (1.0 - z[:-1]) ** 2))


class Rastrigin:
    """Shifted Rastrigin: 10 n + sum(z^2 - 10 cos(2 pi z)), z = x - xopt; ~10^n local minima."""

    def __init__(self, n: int, seed: int = 0):
        rng = np.random.default_rng(3000 + seed)
        self.bounds = [(-5.12, 5.12)] * n
        self.xopt = rng.uniform(-2.0, 2.0, n)

    def __call__(self, x):
        z = np.asarray(x) - self.xopt
        return float(10.0 * z.size + np.sum(z**2 - 10.0 * np.cos(2.0 * np.pi * z)))


class SlowSphere:
    """A sphere that takes ``delay`` seconds per call (for kill and interrupt tests)."""

    def __init__(self, delay: float = 0.0):
        self.delay = delay

    def __call__(self, x):
        if self.delay:
            import time

            time.sleep(self.delay)
        return float(np.sum((np.asarray(x) - 0.3) ** 2))


class Breaks:
    """``fn`` that raises KeyboardInterrupt at its ``at``-th call (as if Ctrl-C arrived mid-run),
    for the resume-to-the-uninterrupted-result tests."""

    def __init__(self, fn, at: int):
        self.fn, self.at, self.calls = fn, at, 0

    def __call__(self, x):
        self.calls += 1
        if self.calls == self.at:
            raise KeyboardInterrupt
        return self.fn(x)
