"""Discrete Chebyshev nets on S² and the K-surfaces whose Gauss maps they are (Section 4, Fig. 9;
Pinkall 2008).

A net is an array N of shape (m+1, n+1, *S) of points; its quads N_{i,j}, N_{i+1,j}, N_{i+1,j+1},
N_{i,j+1} are Φ-parallelograms: the Φ-midpoints of the two diagonals coincide. With the sphere's
geodesic Φ this makes the half-turn about the common midpoint, an isometry of S², swap opposite
corners and so opposite sides: every quad has equal opposite edge lengths, the Chebyshev condition.
The paper's remark that de Casteljau's construction refines parallelograms to parallelograms is the
rule here: each new corner is Φ_2(N_{i,j}, Φ_{1/2}(N_{i+1,j}, N_{i,j+1})), the geodesic segment
through the midpoint run on to t = 2 as Aitken's algorithm runs Φ beyond [0, 1].

Such a net is fixed by its initial points: the first row and column (chebyshev_net), or the
paper's zigzag N_{i,i}, N_{i+1,i} (chebyshev_net_from_zigzag); bezier_chebyshev_net takes the first
row and column from two Bézier curves on S² (Fig. 9's bi-cubic net for four control points each),
sampled at the net's resolution. k_surface integrates Pinkall's formulas to the surface of Gaussian
curvature −1 whose Gauss map is the net.

Every fill runs one vectorised Φ call per anti-diagonal (or per layer off the zigzag's diagonal).
"""

import numpy as np

from . import tolerances
from .decasteljau import bezier
from .errors import ManifoldError, as_count, fail_where
from .sphere import Sphere

S2 = Sphere(2)


def parallelogram_completion(phi, a, b, c):
    """The corner d opposite a of the Φ-parallelogram with diagonals a–d and b–c:
    d = Φ_2(a, Φ_{1/2}(b, c)). For a space's geodesic, Φ_2(a, m) is the geodesic symmetry s_m(a)
    and is taken in the space's closed form (space.reflect): in R^m d = b + c − a; on S² the
    half-turn of a about the geodesic midpoint of b and c (undefined where b and c are antipodal:
    the sphere's segment raises)."""
    middle = phi(b, c, 0.5)
    if phi is phi.space.geodesic:
        return phi.space.reflect(middle, a)
    return phi(a, middle, 2.0)


def _phi(phi):
    return S2.geodesic if phi is None else phi


def chebyshev_net(first_row, first_column, phi=None):
    """The net N (m+1, n+1, *S) with N_{i,0} = first_row[i] and N_{0,j} = first_column[j] (both
    start at N_{0,0}), every quad completed by parallelogram_completion, one anti-diagonal i + j at a
    time. phi: a basic function (default S²'s geodesic)."""
    phi = _phi(phi)
    space = phi.space
    row = space.check(first_row, "first row")
    column = space.check(first_column, "first column")
    k = space.point_ndim
    for name, points in (("first row", row), ("first column", column)):
        if points.ndim != k + 1 or len(points) < 2:
            raise ManifoldError(f"{name}: expected two or more points of {space.name}, shape (count, "
                                f"{', '.join(map(str, space.point_shape))}), got {points.shape}")
    gap = float(space.dist(row[0], column[0]))
    if not gap <= tolerances.MEMBERSHIP:
        raise ManifoldError(f"first column[0]: must be the first row's first point N_0,0 (they are {gap:.3g} apart)")
    m, n = len(row) - 1, len(column) - 1
    net = np.empty((m + 1, n + 1) + space.point_shape)
    net[:, 0], net[0, :] = row, column
    net[0, 0] = row[0]
    for diagonal in range(2, m + n + 1):
        i = np.arange(max(1, diagonal - n), min(m, diagonal - 1) + 1)
        j = diagonal - i
        net[i, j] = _complete(phi, net[i - 1, j - 1], net[i, j - 1], net[i - 1, j], (i, j))
    return net


def _complete(phi, a, b, c, where):
    """parallelogram_completion with its failure naming the quad."""
    try:
        return parallelogram_completion(phi, a, b, c)
    except ManifoldError as error:
        index = error.index[0] if error.index else 0
        i, j = (int(w[index]) for w in where)
        raise ManifoldError(f"Chebyshev net: the quad with new corner N_{i},{j} has no Φ-parallelogram "
                            f"(its diagonal is too long: the net folds over): {error}") from None


def chebyshev_net_from_zigzag(diagonal, beside, phi=None):
    """The square net N (n+1, n+1, *S) from the paper's initial points: N_{i,i} = diagonal[i]
    (n+1 points) and N_{i+1,i} = beside[i] (n points). Each quad is completed from the three corners
    nearer the diagonal, one layer i − j = ±d at a time (the zigzag is a Cauchy problem: it fixes the
    whole square, as a space-like curve does for a hyperbolic equation)."""
    phi = _phi(phi)
    space = phi.space
    on = space.check(diagonal, "diagonal")
    off = space.check(beside, "beside")
    k = space.point_ndim
    if on.ndim != k + 1 or len(on) < 2 or off.shape != (len(on) - 1,) + space.point_shape:
        raise ManifoldError(f"zigzag: expected n + 1 ≥ 2 diagonal points N_i,i and n points N_i+1,i, got "
                            f"shapes {on.shape} and {off.shape}")
    n = len(on) - 1
    net = np.full((n + 1, n + 1) + space.point_shape, np.nan)
    idx = np.arange(n + 1)
    net[idx, idx] = on
    net[idx[1:], idx[:-1]] = off
    i = idx[:-1]                                  # layer −1: N_{i,i+1} opposite N_{i+1,i}
    net[i, i + 1] = _complete(phi, net[i + 1, i], net[i, i], net[i + 1, i + 1], (i, i + 1))
    for d in range(1, n):
        j = np.arange(n - d)                      # layer d + 1: N_{j+d+1,j} opposite N_{j+d,j+1}
        net[j + d + 1, j] = _complete(phi, net[j + d, j + 1], net[j + d, j], net[j + d + 1, j + 1], (j + d + 1, j))
        i = np.arange(n - d)                      # layer −(d + 1): N_{i,i+d+1} opposite N_{i+1,i+d}
        net[i, i + d + 1] = _complete(phi, net[i + 1, i + d], net[i, i + d], net[i + 1, i + d + 1], (i, i + d + 1))
    return net


def bezier_chebyshev_net(row_controls, column_controls, resolution=16, phi=None):
    """The net whose first row and column are the Bézier curves (Definition 2, with `phi`, default
    S²'s geodesic) of `row_controls` and `column_controls` (which share their first point), each
    sampled at resolution + 1 uniform parameters: the bi-cubic net of Fig. 9 for four control
    points each. Returns (resolution + 1, resolution + 1, *S)."""
    phi = _phi(phi)
    resolution = as_count(resolution, "resolution", 1)
    t = np.linspace(0.0, 1.0, resolution + 1)
    return chebyshev_net(bezier(phi, row_controls, t), bezier(phi, column_controls, t), phi)


def chebyshev_defect(net, space=S2):
    """Per quad (m, n): the larger difference of opposite edge lengths (0 for a Chebyshev net)."""
    a, b = space.dist(net[:-1, :-1], net[1:, :-1]), space.dist(net[:-1, 1:], net[1:, 1:])
    c, d = space.dist(net[:-1, :-1], net[:-1, 1:]), space.dist(net[1:, :-1], net[1:, 1:])
    return np.maximum(np.abs(a - b), np.abs(c - d))


def _check_net(net):
    net = S2.check(net, "net")
    if net.ndim != 3 or net.shape[0] < 2 or net.shape[1] < 2:
        raise ManifoldError(f"net: expected shape (m + 1 ≥ 2, n + 1 ≥ 2, 3), got {net.shape}")
    return net


def k_surface(net, origin=(0.0, 0.0, 0.0)):
    """The discrete K-surface f (m+1, n+1, 3) with Gauss map `net` (a Chebyshev net on S²), by
    Pinkall's formulas f_{i+1,j} − f_{i,j} = N_{i+1,j} × N_{i,j}, f_{i,j+1} − f_{i,j} = −N_{i,j+1} × N_{i,j},
    from f_{0,0} = origin. Its Gaussian curvature is −1 (scale f by ρ for −1/ρ²); every vertex star is
    planar and orthogonal to N there, since each edge at f_{i,j} is a cross product with N_{i,j}.
    The two ways round a quad agree exactly when N_{i,j} + N_{i+1,j+1} ∥ N_{i+1,j} + N_{i,j+1}, the
    parallelogram condition (closure_defect)."""
    net = _check_net(net)
    defect = chebyshev_defect(net)
    fail_where(~(defect <= tolerances.MEMBERSHIP), "net", "is not a Chebyshev net: opposite edges of "
               f"this quad differ in length by more than {tolerances.MEMBERSHIP:g}, so Pinkall's formulas "
               "do not close", defect)
    down = np.cross(net[1:, 0], net[:-1, 0])                  # f_{i+1,0} − f_{i,0}
    across = -np.cross(net[:, 1:], net[:, :-1])                # f_{i,j+1} − f_{i,j}
    first = np.concatenate([np.zeros((1, 3)), np.cumsum(down, axis=0)])
    out = first[:, None, :] + np.concatenate([np.zeros((len(net), 1, 3)), np.cumsum(across, axis=1)], axis=1)
    return out + np.asarray(origin, dtype=np.float64)


def closure_defect(net):
    """Per quad (m, n): |(f_{i+1,j} − f_{i,j}) + (f_{i+1,j+1} − f_{i+1,j}) − (f_{i,j+1} − f_{i,j}) −
    (f_{i+1,j+1} − f_{i,j+1})| from Pinkall's formulas, i.e. |(N_{i+1,j} + N_{i,j+1}) × (N_{i,j} + N_{i+1,j+1})|:
    how far the two ways round the quad miss each other."""
    net = np.asarray(net, dtype=np.float64)
    n00, n10, n01, n11 = net[:-1, :-1], net[1:, :-1], net[:-1, 1:], net[1:, 1:]
    one_way = np.cross(n10, n00) - np.cross(n11, n10)
    other_way = -np.cross(n01, n00) + np.cross(n11, n01)
    return np.linalg.norm(one_way - other_way, axis=-1)
