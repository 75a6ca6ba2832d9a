"""Dense and envelope Cholesky solves of the symmetric positive definite mass matrices."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def cholesky_solve(A, b, n, x):
    """Solve A x = b for the leading n x n block of the SPD matrix A (A is overwritten)."""
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        if s <= 0.0:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / d
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= A[i, k] * x[k]
        x[i] = s / A[i, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, n):
            s -= A[k, i] * x[k]
        x[i] = s / A[i, i]
    return True


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def envelope_cholesky_solve(A, b, env, n, x, dinv):
    """Solve A x = b, A SPD given by its lower triangle inside the row envelopes env (A[i, j] = 0
    for j < env[i]); the factor L overwrites that part of A (a Cholesky factor has no fill
    outside the envelope), dinv [n] receives 1 / L[i, i]. Returns False if A is not positive
    definite.

    Column by column (left-looking): column j's entries L[i, j] (i > j inside the envelope) are
    independent dot products, so they overlap in the processor instead of forming one chain of
    dependent subtractions as a row-by-row factorisation does; each diagonal entry takes its
    -L[i, j]^2 terms as soon as each L[i, j] is known. Every entry is formed by the same
    operations in the same order (k ascending) as the row-by-row form: the same bits."""
    for j in range(n):
        ej = env[j]
        s = A[j, j]          # minus L[j, k]^2, k < j, already taken (below)
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        A[j, j] = d
        dj = 1.0 / d
        dinv[j] = dj
        for i in range(j + 1, n):
            ei = env[i]
            if ei > j:
                continue
            s = A[i, j]
            k0 = ei if ei > ej else ej
            for k in range(k0, j):
                s -= A[i, k] * A[j, k]
            lij = s * dj
            A[i, j] = lij
            A[i, i] -= lij * lij
    envelope_solve(A, b, env, n, x, dinv)
    return True


@njit(cache=True, inline="always")
def envelope_solve(L, b, env, n, x, dinv):
    """Solve L L^T x = b with the envelope Cholesky factor L and dinv = 1 / diag(L) that
    envelope_cholesky_solve left (forward, then backward substitution)."""
    for i in range(n):
        s = b[i]
        for k in range(env[i], i):
            s -= L[i, k] * x[k]
        x[i] = s * dinv[i]
    for i in range(n - 1, -1, -1):
        xi = x[i] * dinv[i]
        x[i] = xi
        for k in range(env[i], i):
            x[k] -= L[i, k] * xi
