"""Chebyshev nets on S² and their K-surfaces (issue 22 §3; Section 4 and Fig. 9 of the paper,
Pinkall 2008)."""

import numpy as np
import pytest

import manifolds as mf
import reference
from manifolds import nets

S2 = mf.Sphere(2)
# two cubic Bézier curves on S² from a common corner: Fig. 9's bi-cubic net
ROW = S2.from_directions([[0.2, 0.1, 1], [0.5, 0.15, 1], [0.8, 0.05, 1], [1.1, 0.2, 1]])
COLUMN = S2.from_directions([[0.2, 0.1, 1], [0.25, 0.4, 1], [0.1, 0.8, 1], [0.3, 1.2, 1]])


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


@pytest.fixture
def rng():
    return np.random.default_rng(2008)


@pytest.fixture(scope="module")
def net():
    return nets.bezier_chebyshev_net(ROW, COLUMN, 48)


def test_every_quad_has_equal_opposite_edges(net):
    """The Chebyshev condition, quad by quad: each corner is the half-turn (an isometry) of the
    opposite one, so a quad's defect is the rounding of one half-turn, a few eps, whatever the
    net's size."""
    assert net.shape == (49, 49, 3)
    assert np.abs(np.linalg.norm(net, axis=-1) - 1).max() < 1e-15
    assert nets.chebyshev_defect(net).max() < 1e-14
    t = np.linspace(0, 1, 49)
    assert np.abs(net[:, 0] - mf.bezier(S2.geodesic, ROW, t)).max() < 1e-15
    assert np.abs(net[0, :] - mf.bezier(S2.geodesic, COLUMN, t)).max() < 1e-15


def test_the_net_against_40_digits():
    """Rounding does not build up across the net (the exp/log route for the half-turn did: 0.04
    off at 32 × 32 on this net, while its quads still looked like parallelograms)."""
    t = np.linspace(0, 1, 65)
    row, column = mf.bezier(S2.geodesic, ROW, t), mf.bezier(S2.geodesic, COLUMN, t)
    assert np.abs(nets.chebyshev_net(row, column) - reference.chebyshev_net(row, column)).max() < 1e-13


def test_refining_converges_at_second_order():
    """Doubling the resolution moves the coarse vertices by O(h²): the nets approach the smooth
    Chebyshev net with the two Bézier curves as its first row and column."""
    gaps = []
    for resolution in (16, 32, 64):
        coarse = nets.bezier_chebyshev_net(ROW, COLUMN, resolution)
        fine = nets.bezier_chebyshev_net(ROW, COLUMN, 2 * resolution)
        gaps.append(np.abs(fine[::2, ::2] - coarse).max())
    assert 3.6 < gaps[0] / gaps[1] < 4.4 and 3.6 < gaps[1] / gaps[2] < 4.4


def test_zigzag_and_first_row_and_column_give_the_same_net(net):
    """The paper's initial points N_i,i and N_i+1,i fix the same square net."""
    n = 32
    square = net[:n + 1, :n + 1]
    i = np.arange(n + 1)
    rebuilt = nets.chebyshev_net_from_zigzag(square[i, i], square[i[1:], i[:-1]])
    assert np.abs(rebuilt - square).max() < 1e-13
    assert nets.chebyshev_defect(rebuilt).max() < 1e-14


def test_in_the_plane_the_net_is_a_translation_surface(rng):
    """With R²'s linear Φ a parallelogram is a parallelogram: N_i,j = a_i + b_j − a_0."""
    plane = mf.Euclidean(2)
    a, b = rng.normal(size=(6, 2)), rng.normal(size=(9, 2))
    b[0] = a[0]
    expected = a[:, None, :] + b[None, :, :] - a[0]
    assert np.abs(nets.chebyshev_net(a, b, plane.geodesic) - expected).max() < 1e-14


def test_k_surface_vertex_stars_are_planar_and_orthogonal_to_n(net):
    """Every edge at f_i,j is a cross product with N_i,j: each vertex star lies in the plane
    through f_i,j orthogonal to N_i,j. Checked on the integrated positions, whose differences
    carry the rounding of the sums (about n² eps relative to an edge)."""
    f = nets.k_surface(net)
    m, n = net.shape[:2]
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        i0, i1 = max(0, -di), m - max(0, di)
        j0, j1 = max(0, -dj), n - max(0, dj)
        edge = f[i0 + di:i1 + di, j0 + dj:j1 + dj] - f[i0:i1, j0:j1]
        unit = edge / np.linalg.norm(edge, axis=-1)[..., None]
        assert np.abs(np.sum(unit * net[i0:i1, j0:j1], axis=-1)).max() < 1e-9
    star = np.stack([f[2:, 1:-1], f[:-2, 1:-1], f[1:-1, 2:], f[1:-1, :-2]], axis=-2) - f[1:-1, 1:-1, None, :]
    star /= np.linalg.norm(star, axis=-1)[..., None]
    assert np.linalg.svd(star, compute_uv=False)[..., -1].max() < 1e-9     # four edges in a plane


def test_k_surface_closes_both_ways_round(net):
    """Pinkall's formulas agree round every quad ((N_i+1,j + N_i,j+1) ∥ (N_i,j + N_i+1,j+1)), so
    integrating columns first gives the surface integrated rows first."""
    assert nets.closure_defect(net).max() < 1e-14
    f = nets.k_surface(net)
    across = -np.cross(net[0, 1:], net[0, :-1])                   # f_0,j+1 − f_0,j
    down = np.cross(net[1:], net[:-1])                             # f_i+1,j − f_i,j
    first = np.concatenate([np.zeros((1, 3)), np.cumsum(across, axis=0)])
    columns_first = first[None] + np.concatenate([np.zeros((1, net.shape[1], 3)), np.cumsum(down, axis=0)])
    assert np.abs(columns_first - f).max() < 1e-12


def test_k_surface_has_gaussian_curvature_minus_one():
    """Per quad, the Gauss image's area over the surface's, with the orientation's sign: K → −1 at
    second order in the net's step (|N edge| = φ against |f edge| = sin φ)."""
    errors = []
    for resolution in (16, 32):
        net = nets.bezier_chebyshev_net(ROW, COLUMN, resolution)
        f = nets.k_surface(net)
        normal = net[:-1, :-1] + net[1:, 1:] + net[1:, :-1] + net[:-1, 1:]

        def area(p):
            return np.einsum("...i,...i->...", np.cross(p[1:, 1:] - p[:-1, :-1], p[:-1, 1:] - p[1:, :-1]), normal)

        curvature = area(net) / area(f)
        assert np.all(curvature < 0)
        errors.append(np.abs(curvature + 1).max())
    assert errors[0] < 1e-2 and 3.6 < errors[0] / errors[1] < 4.4


def test_bad_initial_points():
    with raises(r"first column\[0\]: must be the first row's first point"):
        nets.chebyshev_net(ROW, COLUMN[::-1])
    with raises(r"zigzag: expected n \+ 1 ≥ 2 diagonal points"):
        nets.chebyshev_net_from_zigzag(ROW, ROW)
    with raises(r"resolution: must be at least 1"):
        nets.bezier_chebyshev_net(ROW, COLUMN, 0)
    folded = S2.from_directions([[1, 0, 0], [0, 1, 0], [-1, 1e-9, 0]])
    with raises(r"Chebyshev net: the quad with new corner N_1,1 has no Φ-parallelogram"):
        nets.chebyshev_net(folded[:2], np.stack([folded[0], [0, -1, 0]]))
    not_a_net = S2.from_directions(np.random.default_rng(0).normal(size=(3, 3, 3)))
    with raises(r"net\[\d, \d\]: is not a Chebyshev net"):
        nets.k_surface(not_a_net)
