"""A 40-digit judge for the engine's closed forms, in Python's decimal module (no extra test
dependency): sin and cos by their series, and small symmetric matrices by Cholesky and cyclic
Jacobi rotations. Inputs are float64 values taken as exact; results are rounded back to float64,
so a difference from the engine is the engine's error (to 1e-16 relative)."""

from decimal import Decimal, localcontext

import numpy as np

DIGITS = 40


def _context():
    return localcontext(prec=DIGITS, Emax=10 ** 8, Emin=-10 ** 8)


def _dec(value):
    return Decimal(float(value))


def _series(x, first, start):
    """Σ_k (−1)^k x^{2k+start} / (2k+start)! until the terms vanish at this precision."""
    term, total, k = first, first, start
    eps = Decimal(10) ** (-DIGITS - 5)
    while abs(term) > eps * max(abs(total), Decimal(1)):
        term = -term * x * x / ((k + 1) * (k + 2))
        total += term
        k += 2
    return total


def _sin(x):
    return _series(x, x, 1)


def _cos(x):
    return _series(x, Decimal(1), 0)


def coefficient(name, theta):
    """The SO(3)/SE(3) coefficient functions of manifolds.linalg at one angle θ ∈ (0, π]."""
    with _context():
        s = _dec(theta)
        sin, cos = _sin(s), _cos(s)
        half_sin, half_cos = _sin(s / 2), _cos(s / 2)
        value = {
            "sin_over": sin / s,
            "one_minus_cos_over_square": 2 * half_sin ** 2 / s ** 2,
            "minus_sin_over_cube": (s - sin) / s ** 3,
            "inverse_jacobian_coefficient": (1 - (s / 2) * half_cos / half_sin) / s ** 2,
        }[name]
        return float(value)


def half_angle_tangent(theta):
    """2 tan(θ/2), the length of Cayley's log (Example 17) of a rotation by θ."""
    with _context():
        s = _dec(theta) / 2
        return float(2 * _sin(s) / _cos(s))


# -- matrices (lists of lists of Decimal) -------------------------------------------------------
def _matrix(a):
    return [[_dec(v) for v in row] for row in np.asarray(a, dtype=np.float64)]


def _float(m):
    return np.array([[float(v) for v in row] for row in m])


def _matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def _transpose(a):
    return [list(row) for row in zip(*a)]


def _cholesky(a):
    n = len(a)
    low = [[Decimal(0)] * n for _ in range(n)]
    for j in range(n):
        low[j][j] = (a[j][j] - sum(low[j][k] ** 2 for k in range(j))).sqrt()
        for i in range(j + 1, n):
            low[i][j] = (a[i][j] - sum(low[i][k] * low[j][k] for k in range(j))) / low[j][j]
    return low


def _lower_inverse(low):
    n = len(low)
    inv = [[Decimal(0)] * n for _ in range(n)]
    for j in range(n):
        inv[j][j] = 1 / low[j][j]
        for i in range(j + 1, n):
            inv[i][j] = -sum(low[i][k] * inv[k][j] for k in range(j, i)) / low[i][i]
    return inv


def _jacobi(a, sweeps=60):
    """Eigenvalues and eigenvectors (columns) of a symmetric matrix by cyclic Jacobi rotations."""
    n = len(a)
    a = [row[:] for row in a]
    v = [[Decimal(int(i == j)) for j in range(n)] for i in range(n)]
    tiny = Decimal(10) ** (-2 * DIGITS)
    for _ in range(sweeps):
        off = sum(a[i][j] ** 2 for i in range(n) for j in range(n) if i != j)
        if off <= tiny * sum(a[i][i] ** 2 for i in range(n)):
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if abs(a[p][q]) <= tiny * (abs(a[p][p]) + abs(a[q][q])):
                    continue
                theta = (a[q][q] - a[p][p]) / (2 * a[p][q])
                t = (1 if theta >= 0 else -1) / (abs(theta) + (theta * theta + 1).sqrt())
                c = 1 / (t * t + 1).sqrt()
                s = t * c
                for k in range(n):
                    a[k][p], a[k][q] = c * a[k][p] - s * a[k][q], s * a[k][p] + c * a[k][q]
                for k in range(n):
                    a[p][k], a[q][k] = c * a[p][k] - s * a[q][k], s * a[p][k] + c * a[q][k]
                for k in range(n):
                    v[k][p], v[k][q] = c * v[k][p] - s * v[k][q], s * v[k][p] + c * v[k][q]
    return [a[i][i] for i in range(n)], v


def _middle(x, y):
    """L⁻¹ y L⁻ᵀ and L, for x = L Lᵀ."""
    low = _cholesky(x)
    inverse = _lower_inverse(low)
    return _matmul(_matmul(inverse, y), _transpose(inverse)), low


def spd_distance(x, y):
    """‖log(x^{-1/2} y x^{-1/2})‖_F (Example 18) of one pair of SPD matrices."""
    with _context():
        middle, _ = _middle(_matrix(x), _matrix(y))
        eigenvalues, _ = _jacobi(middle)
        return float(sum(w.ln() ** 2 for w in eigenvalues).sqrt())


def spd_geodesic(x, y, t):
    """x^{1/2} (x^{-1/2} y x^{-1/2})^t x^{1/2}, computed as L (L⁻¹ y L⁻ᵀ)^t Lᵀ."""
    with _context():
        middle, low = _middle(_matrix(x), _matrix(y))
        w, v = _jacobi(middle)
        n, tt = len(w), _dec(t)
        power = [[sum(v[i][k] * (tt * w[k].ln()).exp() * v[j][k] for k in range(n)) for j in range(n)]
                 for i in range(n)]
        return _float(_matmul(_matmul(low, power), _transpose(low)))


def _solve(a, b):
    """a⁻¹ b by Gaussian elimination with partial pivoting."""
    n, k = len(a), len(b[0])
    m = [list(a[i]) + list(b[i]) for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda i: abs(m[i][c]))
        m[c], m[p] = m[p], m[c]
        for i in range(c + 1, n):
            f = m[i][c] / m[c][c]
            m[i] = [m[i][j] - f * m[c][j] for j in range(n + k)]
    out = [[Decimal(0)] * k for _ in range(n)]
    for i in range(n - 1, -1, -1):
        for j in range(k):
            out[i][j] = (m[i][n + j] - sum(m[i][l] * out[l][j] for l in range(i + 1, n))) / m[i][i]
    return out


def rational(x, y, t):
    """Example 4: x ((1 − t) y + t x)⁻¹ y."""
    with _context():
        a, b, tt = _matrix(x), _matrix(y), _dec(t)
        mean = [[(1 - tt) * b[i][j] + tt * a[i][j] for j in range(len(a))] for i in range(len(a))]
        return _float(_matmul(a, _solve(mean, b)))


def cayley_log(z):
    """Example 17: −2 (I − z)(I + z)⁻¹ of one 3×3 matrix."""
    with _context():
        m = _matrix(z)
        n = len(m)
        plus = [[int(i == j) + m[i][j] for j in range(n)] for i in range(n)]
        minus = [[int(i == j) - m[i][j] for j in range(n)] for i in range(n)]
        # (I − z)(I + z)⁻¹ = (I + z)⁻¹(I − z): both are functions of z
        return -2 * _float(_solve(plus, minus))


def _symmetric_function(a, fn):
    w, v = _jacobi(a)
    n = len(a)
    return [[sum(v[i][k] * fn(w[k]) * v[j][k] for k in range(n)) for j in range(n)] for i in range(n)]


def spd_exp(x, v):
    """L exp(L⁻¹ v L⁻ᵀ) Lᵀ for x = L Lᵀ (Example 18's Exp)."""
    with _context():
        low = _cholesky(_matrix(x))
        inverse = _lower_inverse(low)
        middle = _matmul(_matmul(inverse, _matrix(v)), _transpose(inverse))
        return _float(_matmul(_matmul(low, _symmetric_function(middle, lambda w: w.exp())), _transpose(low)))


def spd_log(x, y):
    """L log(L⁻¹ y L⁻ᵀ) Lᵀ for x = L Lᵀ (Example 18's Log)."""
    with _context():
        middle, low = _middle(_matrix(x), _matrix(y))
        return _float(_matmul(_matmul(low, _symmetric_function(middle, lambda w: w.ln())), _transpose(low)))


def chebyshev_net(first_row, first_column):
    """The Chebyshev net on S² with this first row and column, each corner the half-turn of the
    opposite one about the normalised sum of the other two, in 40 digits, rounded at the end."""
    with _context():
        row = [[_dec(v) for v in p] for p in np.asarray(first_row)]
        column = [[_dec(v) for v in p] for p in np.asarray(first_column)]
        net = [[None] * len(column) for _ in row]
        for i, p in enumerate(row):
            net[i][0] = p
        for j, p in enumerate(column):
            net[0][j] = p
        for i in range(1, len(row)):
            for j in range(1, len(column)):
                a, b, c = net[i - 1][j - 1], net[i][j - 1], net[i - 1][j]
                s = [bk + ck for bk, ck in zip(b, c)]
                length = sum(v * v for v in s).sqrt()
                m = [v / length for v in s]
                dot = sum(ak * mk for ak, mk in zip(a, m))
                net[i][j] = [2 * dot * mk - ak for ak, mk in zip(a, m)]
        return np.array([[[float(v) for v in p] for p in line] for line in net])
