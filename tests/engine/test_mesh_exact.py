"""Exact shortest geodesics (manifolds/mesh/exact.py) against the exact MMP oracle on real scans
and CAD models, between vertices and between surface points, and the search's own guarantees.

The meshes: the Stanford bunny scanned at 9,999 triangles (holes in its base: boundary), a bone
scan, and CAD models (an airplane, a nut, an ant), from pymeshlab's and pyvista's wheels. The
search was developed on the synthetic meshes of the other tests and on the bunny; the bone, the
airplane, the nut and the ant were never tuned on.
"""

import math

import numpy as np
import pytest

from manifolds.mesh import MeshSurface
from manifolds.mesh.sleeve import _in_plane
from meshes import bumpy_patch, icosphere, noisy, torus
from real_data import load, oracle, points_as_vertices

#: Both methods are exact; they differ by rounding, which grows with the number of triangles a
#: path crosses (here up to a few hundred): far below this.
AGREE = 1e-9

REAL = ["bunny10k_textured.obj", "bone.ply", "airplane.obj", "nut.ply", "ant.ply"]


def surface(name):
    return MeshSurface(*load(name), name=name)


def main_component(mesh):
    return np.flatnonzero(mesh.component == np.bincount(mesh.component).argmax())


def vertex_pairs(mesh, rng, count, near):
    """Vertex pairs (as surface points) of the main component: far ones anywhere, near ones a tenth of
    the mesh's size apart or less."""
    vertices = np.unique(mesh.triangles[main_component(mesh)])
    pairs = []
    while len(pairs) < count:
        i = int(rng.choice(vertices))
        if near:
            offset = np.linalg.norm(mesh.vertices[vertices] - mesh.vertices[i], axis=1)
            j = int(vertices[np.argmin(np.abs(offset - rng.uniform(0.02, 0.1) * mesh.scale))])
        else:
            j = int(rng.choice(vertices))
        if i != j:
            pairs.append((i, j))
    corners = mesh.topology.vertex_corner
    return [np.array([[c // 3, *np.eye(3)[c % 3]] for c in corners[[i, j]]]) for i, j in pairs]


def surface_point_pairs(mesh, rng, count):
    """Random surface points of the main component, some moved onto an edge or a vertex."""
    triangles = main_component(mesh)
    weights = mesh.area[triangles] / mesh.area[triangles].sum()
    chosen = rng.choice(triangles, size=2 * count, p=weights)
    points = mesh.surface_points(chosen, rng.dirichlet([1, 1, 1], size=2 * count))
    points[::5, 1:] = [0.5, 0.5, 0.0]                  # on an edge
    points[3::7, 1:] = [0.0, 0.0, 1.0]                 # at a vertex
    return list(points.reshape(count, 2, 4))


def oracle_distances(mesh, pairs):
    """The MMP distances between the points of each pair, on the mesh with the points made vertices."""
    vertices, triangles, ids = points_as_vertices(mesh, np.concatenate(pairs))
    exact, number = oracle(vertices, triangles)
    ids = number[ids]
    return np.array([exact.geodesicDistance(int(ids[2 * k]), int(ids[2 * k + 1]))[0] for k in range(len(pairs))])


@pytest.mark.parametrize("name", REAL)
def test_vertex_pairs_near_and_far_agree_with_mmp(name):
    mesh = surface(name)
    exact, number = oracle(mesh.vertices, mesh.triangles)
    rng = np.random.default_rng(17)
    pairs = vertex_pairs(mesh, rng, 12, near=True) + vertex_pairs(mesh, rng, 8, near=False)
    found = mesh.dist(np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs]))
    for pair, length in zip(pairs, found):
        i, j = (int(mesh.triangles[int(p[0]), int(np.argmax(p[1:]))]) for p in pair)
        distance, _ = exact.geodesicDistance(int(number[i]), int(number[j]))
        assert abs(length - distance) <= AGREE * distance, (name, i, j, length, distance)


@pytest.mark.parametrize("name", REAL[:3])
def test_surface_point_pairs_agree_with_mmp(name):
    """Points inside triangles, on edges and at vertices: the oracle measures them as vertices of
    the same surface split there."""
    mesh = surface(name)
    pairs = surface_point_pairs(mesh, np.random.default_rng(5), 16)
    found = np.array([path.length for path in mesh.shortest_paths.exact_paths(*np.stack(pairs, axis=1))])
    expected = oracle_distances(mesh, pairs)
    assert np.abs(found - expected).max() <= AGREE * expected.min()


@pytest.mark.parametrize("build", [torus, bumpy_patch, lambda: (noisy(icosphere(3)[0], 0.02), icosphere(3)[1])],
                         ids=["torus", "bumpy patch with boundary", "noisy icosphere"])
def test_surface_point_pairs_on_synthetic_meshes_agree_with_mmp(build):
    mesh = MeshSurface(*build())
    pairs = surface_point_pairs(mesh, np.random.default_rng(9), 20)
    found = np.array([path.length for path in mesh.shortest_paths.exact_paths(*np.stack(pairs, axis=1))])
    assert np.abs(found - oracle_distances(mesh, pairs)).max() <= AGREE * found.min()


@pytest.mark.parametrize("name", ["bunny10k_textured.obj", "nut.ply"])
def test_distance_is_symmetric_and_both_ways_give_one_path(name):
    """dist(a, b) = dist(b, a) to 1e-12 relative, and path(b, a) is path(a, b) walked back: the
    same points."""
    mesh = surface(name)
    pairs = surface_point_pairs(mesh, np.random.default_rng(3), 12)
    sources, targets = np.stack(pairs, axis=1)
    forward = mesh.shortest_paths.exact_paths(sources, targets)
    backward = mesh.shortest_paths.exact_paths(targets, sources)
    for one, other in zip(forward, backward):
        assert abs(one.length - other.length) <= 1e-12 * one.length
        assert np.allclose(mesh.positions(one.points()), mesh.positions(other.points())[::-1], atol=0, rtol=0)


def test_searches_together_give_what_each_gives_alone():
    mesh = surface("bone.ply")
    pairs = surface_point_pairs(mesh, np.random.default_rng(4), 10)
    together = mesh.exact_geodesics.solve_many(*np.stack(pairs, axis=1))
    for (a, b), certificate in zip(pairs, together):
        alone = mesh.exact_geodesics.solve(a, b)
        assert alone.length == certificate.length and alone.sleeve == certificate.sleeve


def test_the_funnel_in_the_certificate_sleeve_gives_its_length():
    """The path is traced back as a sleeve; the funnel's shortest path through it has the
    search's length (it cannot be shorter than the shortest, nor longer than the search's path,
    which lies in the sleeve)."""
    mesh = surface("bunny10k_textured.obj")
    paths = mesh.shortest_paths
    for a, b in surface_point_pairs(mesh, np.random.default_rng(8), 12):
        certificate = mesh.exact_geodesics.solve(a, b)
        corners, portals = paths.layout.unfold(certificate.sleeve)
        funnel = paths.layout.funnel(_in_plane(certificate.source, corners[0]), _in_plane(certificate.target, corners[-1]),
                              portals)
        length = sum(math.dist(p[0], q[0]) for p, q in zip(funnel[:-1], funnel[1:]))
        assert abs(length - certificate.length) <= 1e-12 * certificate.length


def test_the_search_stays_inside_the_ellipse_of_the_answer():
    """A near pair on the 56,172-triangle bunny scan: the windows propagated lie in triangles
    that meet the ellipsoid |x − a| + |x − b| ≤ L, a small part of the mesh."""
    mesh = surface("bunny.obj")
    a, b = vertex_pairs(mesh, np.random.default_rng(1), 1, near=True)[0]
    solver = mesh.exact_geodesics
    search = type(solver).solve_many.__globals__["_Search"](solver, a[None], b[None])
    certificate = search.run()[0]
    halves = np.concatenate([ints[:, 0] for _, ints in search.windows])
    corners = mesh.vertices[mesh.triangles[halves // 3]]
    ends = mesh.positions(np.stack([a, b]))
    nearest = np.min(np.linalg.norm(corners - ends[0], axis=2) + np.linalg.norm(corners - ends[1], axis=2), axis=1)
    longest = mesh.edge_length.reshape(-1, 3)[halves // 3].max(axis=1)
    assert np.all(nearest - 2 * longest <= certificate.length * (1 + 1e-12))
    assert len(np.unique(halves // 3)) < 0.05 * len(mesh.triangles)


def test_a_flat_grid_with_a_sliver_gives_the_straight_path():
    """A flat grid with one vertex moved to within 1e-9 of an edge of its star (still flat): the
    shortest path between points across it is the straight segment."""
    n = 8
    x, y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    index = lambda i, j: i * (n + 1) + j
    triangles = [(index(i, j), index(i + 1, j), index(i + 1, j + 1)) for i in range(n) for j in range(n)]
    triangles += [(index(i, j), index(i + 1, j + 1), index(i, j + 1)) for i in range(n) for j in range(n)]
    moved = index(4, 4)
    # to within 1e-9 of the middle of its star's edge from (4, 3) to (5, 4), inside the star
    vertices[moved, :2] = np.array([4.5, 3.5]) / n + 1e-9 * np.array([-1.0, 1.0]) / math.sqrt(2)
    mesh = MeshSurface(vertices, np.array(triangles))
    assert abs(mesh.angle_sum[mesh.input_vertex[moved]] - 2 * np.pi) < 1e-12
    # a segment across that edge, through the sliver beside it
    (a, b), _ = mesh.closest_points([[0.40, 0.55, 0.0], [0.75, 0.45, 0.0]])
    for exact in (True, False):
        assert mesh.path(a, b, exact=exact).length == pytest.approx(math.dist((0.40, 0.55), (0.75, 0.45)), rel=1e-12)
