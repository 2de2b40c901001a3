"""Shortest geodesics on meshes: closed forms, local optimality, and the exact MMP oracle."""

import math
import os
import warnings

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface, ShortestPaths
from manifolds.mesh.locally import _run_at
from meshes import bumpy_patch, icosphere, noisy, torus

DATA = os.path.join(os.path.dirname(__file__), "..", "data")


def grid(n=8, size=1.0, keep=lambda i, j: True):
    """A planar n × n grid of squares (two triangles each); `keep` selects the squares."""
    index = lambda i, j: i * (n + 1) + j
    x, y = np.meshgrid(np.linspace(0, size, n + 1), np.linspace(0, size, n + 1), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    triangles = []
    for i in range(n):
        for j in range(n):
            if keep(i, j):
                triangles += [(index(i, j), index(i + 1, j), index(i + 1, j + 1)),
                              (index(i, j), index(i + 1, j + 1), index(i, j + 1))]
    used = np.unique(triangles)
    remap = np.full(len(vertices), -1)
    remap[used] = np.arange(len(used))
    return vertices[used], remap[np.array(triangles)]


def suzanne():
    data = np.load(os.path.join(DATA, "suzanne.npz"))
    return data["vertices"], data["triangles"]


def check_pieces(mesh, path):
    """Every piece stays inside its triangle; consecutive pieces meet; nothing is NaN."""
    assert np.all(np.isfinite(path.start)) and np.all(np.isfinite(path.end))
    for bary in (path.start, path.end):
        assert bary.min() >= -1e-12 and np.abs(bary.sum(axis=1) - 1).max() < 1e-12
    ends = mesh.positions(np.concatenate([path.triangles[:, None], path.end], axis=1))
    starts = mesh.positions(np.concatenate([path.triangles[:, None], path.start], axis=1))
    assert np.abs(ends[:-1] - starts[1:]).max(initial=0.0) < 1e-9 * max(1.0, mesh.scale)


def test_planar_path_is_the_straight_segment():
    mesh = MeshSurface(*grid())
    paths = ShortestPaths(mesh)
    (a, b), _ = mesh.closest_points([[0.05, 0.13, 0], [0.93, 0.71, 0]])
    path = paths.path(a, b)
    assert path.length == pytest.approx(math.hypot(0.88, 0.58), rel=1e-13)
    check_pieces(mesh, path)
    middle = mesh.positions(path.point_at(0.5))
    assert np.abs(middle - [0.49, 0.42, 0]).max() < 1e-13


def test_path_wraps_around_the_reflex_corner_of_an_l_shape():
    """In an L-shaped plate (a boundary with a reflex corner) the shortest path bends there."""
    mesh = MeshSurface(*grid(8, 1.0, keep=lambda i, j: i < 4 or j < 4))
    paths = ShortestPaths(mesh)
    (a, b), _ = mesh.closest_points([[0.9, 0.1, 0], [0.1, 0.9, 0]])
    path = paths.path(a, b)
    corner = np.array([0.5, 0.5])
    expected = np.linalg.norm(corner - [0.9, 0.1]) + np.linalg.norm(corner - [0.1, 0.9])
    assert path.length == pytest.approx(expected, rel=1e-13)
    check_pieces(mesh, path)


def test_path_over_a_cube_edge_is_the_unfolded_segment():
    vertices, faces = grid(4)
    # fold the grid's upper half up by 90°: two faces of a cube meeting at y = 0.5
    folded = vertices.copy()
    up = vertices[:, 1] > 0.5
    folded[up, 2] = vertices[up, 1] - 0.5
    folded[up, 1] = 0.5
    mesh = MeshSurface(folded, faces)
    (a, b), _ = mesh.closest_points([[0.1, 0.2, 0], [0.8, 0.5, 0.35]])
    path = ShortestPaths(mesh).path(a, b)
    assert path.length == pytest.approx(math.hypot(0.7, 0.3 + 0.35), rel=1e-13)


def test_points_on_different_components_are_an_error():
    vertices, triangles = grid(2)
    mesh = MeshSurface(np.concatenate([vertices, vertices + [0, 0, 1]]),
                       np.concatenate([triangles, triangles + len(vertices)]))
    a, b = mesh.at_vertices(np.array([0, len(vertices) + 1]))
    with pytest.raises(mf.ManifoldError, match="different connected components"):
        ShortestPaths(mesh).path(a, b)


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e4])
def test_scale_invariance(scale):
    vertices, faces = torus(16, 8)
    reference = MeshSurface(vertices, faces)
    scaled = MeshSurface(vertices * scale, faces)
    a, b = reference.at_vertices(np.array([3, 70]))
    base = ShortestPaths(reference).path(a, b)
    path = ShortestPaths(scaled).path(a, b)
    assert path.length == pytest.approx(scale * base.length, rel=1e-12)
    assert np.array_equal(path.triangles, base.triangles)
    check_pieces(scaled, path)


def test_point_at_walks_the_path_at_constant_speed():
    mesh = MeshSurface(*bumpy_patch())
    a, b = mesh.at_vertices(np.array([20, 250]))
    path = ShortestPaths(mesh).path(a, b)
    fractions = np.linspace(0, 1, 41)
    points = np.array([mesh.positions(path.point_at(f)) for f in fractions])
    assert np.abs(points[0] - mesh.positions(a)).max() < 1e-15
    assert np.abs(points[-1] - mesh.positions(b)).max() < 1e-12
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert steps.sum() <= path.length * (1 + 1e-12)
    assert steps.max() <= path.length / 40 * (1 + 1e-9)


def _bend_angles(paths, source, target):
    """The far-side angle at every vertex the locally shortest path bends around."""
    best = paths.locally.tighten(paths.graph.initial_sleeve(source, target), source, target)
    _, sleeve, corners, _, path, _, _ = best
    out = []
    for k in range(1, len(path) - 1):
        if not paths.mesh.topology.is_boundary_vertex[path[k][1]]:
            out.append(paths.locally.far_side_angle(paths.locally.view(sleeve, corners), path, k)[0])
    return out


def test_paths_pass_vertices_only_where_both_angles_are_at_least_pi():
    """On a noisy sphere every vertex is a cone or a saddle: a locally shortest path never runs
    through a cone vertex and passes a saddle on its long side only."""
    vertices, faces = icosphere(3)
    mesh = MeshSurface(noisy(vertices, 0.02), faces)
    paths = ShortestPaths(mesh)
    rng = np.random.default_rng(4)
    bends = 0
    for _ in range(15):
        a, b = mesh.at_vertices(rng.choice(len(vertices), 2, replace=False))
        for angle in _bend_angles(paths, a, b):
            bends += 1
            assert angle >= math.pi - 1e-9
    assert bends > 0


def test_the_straight_walk_crosses_the_triangles_the_segment_crosses():
    """On a planar grid, the warm start's walk from one point towards another (its direction from
    any sleeve holding both) gives the triangles that the straight segment between them crosses,
    in order: found independently by locating dense samples of the segment; its straight path in
    the walk's own unfolding is the segment; and no walk starts from a point on an edge."""
    vertices, triangles = grid(n=8)
    mesh = MeshSurface(vertices, triangles=triangles)
    shortest = mesh.shortest_paths
    rng = np.random.default_rng(12)
    first = vertices[triangles][:, 0, :2]
    e1, e2 = (vertices[triangles][:, k, :2] - first for k in (1, 2))
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    for _ in range(20):
        ends, _ = mesh.closest_points(np.concatenate([rng.uniform(0.05, 0.95, size=(2, 2)), np.zeros((2, 1))], axis=1))
        sleeve = shortest.graph.initial_sleeve(ends[0], ends[1])
        corners, _ = shortest.layout.unfold(sleeve)
        walked, line = shortest.locally.straight_sleeve(sleeve, corners, ends[0], ends[1])
        a, b = mesh.positions(ends)[:, :2]
        assert line is not None and line[1] == walked and line[0] == pytest.approx(math.dist(a, b), rel=1e-12)
        assert len(line[4]) == 2 and len(line[3]) == len(walked) - 1
        d = a + np.linspace(0, 1, 4001)[:, None, None] * (b - a) - first          # (samples, T, 2)
        v = (d[..., 0] * e2[:, 1] - d[..., 1] * e2[:, 0]) / det
        w = (e1[:, 0] * d[..., 1] - e1[:, 1] * d[..., 0]) / det
        inside = (v > 1e-9) & (w > 1e-9) & (v + w < 1 - 1e-9)
        located = np.argmax(inside, axis=1)[inside.any(axis=1)]
        crossed = located[np.concatenate([[True], located[1:] != located[:-1]])].tolist()
        assert walked == crossed
    edge_point = np.array([0.0, 0.5, 0.5, 0.0])          # on the edge opposite corner 0 of triangle 0
    assert shortest.locally.straight_sleeve([0], shortest.layout.unfold([0])[0], edge_point, ends[1]) is None


def test_a_walk_aimed_off_walks_again_along_its_own_unfolding():
    """Aimed past the target (its direction read off corners moved a little, as a nearby sleeve
    gives), the walk reaches the target's triangle through other triangles than the segment
    crosses, or runs past the target beside it; walked again along the direction in its own
    unfolding (joined to the target in the second case), it finds the straight segment. A walk
    that passes the target farther away than a few triangles gives up."""
    vertices, triangles = grid(n=16)
    mesh = MeshSurface(vertices, triangles=triangles)
    shortest = mesh.shortest_paths
    ends, _ = mesh.closest_points([[0.12, 0.21, 0.0], [0.83, 0.67, 0.0]])
    exact = math.dist(*mesh.positions(ends)[:, :2])
    sleeve = shortest.graph.initial_sleeve(ends[0], ends[1])
    corners, _ = shortest.layout.unfold(sleeve)
    outcomes = []
    for shift in np.linspace(-0.3, 0.3, 61):
        aimed = corners[:-1] + [[z + shift * complex(-0.6, 0.8) for z in corners[-1]]]   # across the segment
        first = shortest.locally.straight_sleeve(sleeve, aimed, ends[0], ends[1], retries=0)
        if first is not None and first[1] is not None:
            continue                                               # straight at once
        walked = shortest.locally.straight_sleeve(sleeve, aimed, ends[0], ends[1])
        outcomes.append(("past" if first is None else "edge", walked is not None and walked[1] is not None))
        if outcomes[-1][1]:
            line = walked[1]
            assert line[0] == pytest.approx(exact, rel=1e-12) and len(line[4]) == 2
    assert outcomes.count(("edge", True)) >= 2 and outcomes.count(("past", True)) >= 2
    assert ("edge", False) not in outcomes and ("past", False) in outcomes       # too far beside


def test_shooting_many_pairs_at_once_finds_the_straight_segments_of_a_plane():
    """On a planar grid every pair of points inside triangles is joined by a straight segment
    through no vertex (almost surely): shot all at once, each path is that segment, through the
    triangles a global search crosses, its pieces meeting edge to edge; a pair inside one
    triangle is a single piece."""
    vertices, triangles = grid(n=12)
    mesh = MeshSurface(vertices, triangles=triangles)
    shortest = mesh.shortest_paths
    rng = np.random.default_rng(31)
    triangle = rng.integers(len(mesh.triangles), size=(40, 2))
    triangle[-1, 1] = triangle[-1, 0]
    ends = mesh.surface_points(triangle.ravel(), rng.dirichlet([2, 2, 2], size=80)).reshape(40, 2, 4)
    found = shortest.shoot(ends[:, 0], ends[:, 1])
    assert all(path is not None for path in found)
    for (a, b), path in zip(ends, found):
        exact = shortest.path(a, b)
        assert path.length == pytest.approx(math.dist(*mesh.positions(np.stack([a, b]))), rel=1e-12)
        assert path.triangles.tolist() == exact.triangles.tolist() and path.bends == 0
        assert np.abs(mesh.positions(path.point_at(0.3)) - mesh.positions(exact.point_at(0.3))).max() < 1e-13
        assert np.abs(path.first_direction - exact.first_direction).max() < 1e-12
        check_pieces(mesh, path)
    assert len(found[-1].triangles) == 1


def test_shooting_on_a_sphere_aims_again_and_leaves_what_is_not_straight():
    """On a coarse icosphere the chord is a rough aim: the second and third walks, aimed along
    the segment in the first walk's own unfolding, find more straight paths than one walk
    alone. Each path shot is straight (it passes no vertex: locally shortest) and never shorter
    than the exact path; nearly all are the exact path (lengths to 1e-12, the same triangles),
    the rest a straight geodesic of another route past a cone vertex, up to 1e-4 longer. A
    pair across the reflex corner of an L-shaped plate has no straight path: None, where the
    search bends round the corner; so has a pair on two components."""
    mesh = MeshSurface(*icosphere(3))
    shortest = mesh.shortest_paths
    rng = np.random.default_rng(8)
    sources = mesh.random(rng, 60)
    towards = mesh.positions(sources) + 0.9 * rng.normal(size=(60, 3))
    targets, _ = mesh.closest_points(towards / np.linalg.norm(towards, axis=1, keepdims=True))
    found = shortest.shoot(sources, targets)
    once = shortest.shoot(sources, targets, retries=0)
    hits = [k for k, path in enumerate(found) if path is not None]
    assert len(hits) > sum(path is not None for path in once) and len(hits) > 30
    same = 0
    for k in hits:
        exact = shortest.path(sources[k], targets[k])
        assert found[k].bends == 0 and exact.length * (1 - 1e-12) <= found[k].length <= exact.length * (1 + 1e-4)
        same += found[k].length <= exact.length * (1 + 1e-12) and found[k].triangles.tolist() == exact.triangles.tolist()
        check_pieces(mesh, found[k])
    assert same >= 0.9 * len(hits)
    plate = MeshSurface(*grid(8, 1.0, keep=lambda i, j: i < 4 or j < 4))
    (a, b), _ = plate.closest_points([[0.9, 0.1, 0], [0.1, 0.9, 0]])
    # the shortest path runs along the line x + y = 1 through the corner (and through the grid's
    # vertices on that line): no straight path inside triangles
    assert plate.shortest_paths.shoot(a[None], b[None]) == [None]
    assert plate.path(a, b).length == pytest.approx(2 * math.hypot(0.4, 0.4), rel=1e-12) and plate.path(a, b).bends >= 1
    vertices, triangles = grid(n=2)
    apart = MeshSurface(np.concatenate([vertices, vertices + [3.0, 0, 0]]), np.concatenate([triangles, triangles + 9]))
    (a, b), _ = apart.closest_points([[0.3, 0.6, 0], [3.4, 0.2, 0]])
    assert apart.shortest_paths.shoot(a[None], b[None]) == [None]


def test_shooting_crosses_a_zero_area_face_and_starts_from_none():
    """On a flat plate with a zero-area triangle in a T-junction the shot path across it is the
    straight segment, finite, its pieces meeting; a start inside the zero-area triangle (it has
    no plane to aim in) gives None, with no numpy warning."""
    vertices = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 0]], dtype=float)
    mesh = MeshSurface(vertices, [(0, 1, 4), (1, 2, 4), (0, 4, 2), (0, 2, 3)])
    shortest = mesh.shortest_paths
    (a, b), _ = mesh.closest_points([[1.7, 0.2, 0], [0.2, 1.5, 0]])
    flat = np.array([float(np.argmin(mesh.area)), 0.2, 0.3, 0.5])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        across, inside = shortest.shoot(np.stack([a, flat]), np.stack([b, b]))
    assert inside is None and across.length == pytest.approx(math.hypot(1.5, 1.3), rel=1e-12)
    check_pieces(mesh, across)


def test_the_walk_leaves_a_vertex_through_the_triangle_the_segment_enters():
    """From a vertex of a planar grid, the walk turns round the vertex's fan to the triangle the
    segment towards the target leaves through: the path in the walked sleeve is the straight
    segment, for targets in every direction."""
    vertices, triangles = grid(n=8)
    mesh = MeshSurface(vertices, triangles=triangles)
    shortest = mesh.shortest_paths
    centre = int(np.argmin(np.linalg.norm(vertices - [0.5, 0.5, 0.0], axis=1)))
    source = mesh.at_vertices([centre])[0]
    for angle in np.linspace(0.1, 2 * math.pi, 12, endpoint=False):
        aim = vertices[centre] + 0.37 * np.array([math.cos(angle), math.sin(angle), 0.0])
        target = mesh.closest_points([aim])[0][0]
        sleeve = shortest.graph.nearby_sleeve(source, target)
        corners, _ = shortest.layout.unfold(sleeve)
        walked, _ = shortest.locally.straight_sleeve(sleeve, corners, source, target)
        length, _, _, _, path, _, _ = shortest.locally.tighten(walked, source, target)
        assert len(path) == 2 and length == pytest.approx(math.dist(vertices[centre], aim), rel=1e-12)


def test_the_search_graph_diagonals_are_the_unfolded_distances():
    """On a plane every diagonal step is the distance between the two far corners where their
    pair of triangles is convex at the shared edge, and infinite where it is not (a moved vertex
    makes some pairs non-convex); and a path across the plate is straight."""
    vertices, triangles = grid(n=6)
    vertices = vertices.copy()
    middle = int(np.argmin(np.linalg.norm(vertices - [0.5, 0.5, 0.0], axis=1)))
    vertices[middle, :2] += [0.13, 0.07]                       # still planar, some pairs now reflex
    mesh = MeshSurface(vertices, triangles=triangles)
    shortest = mesh.shortest_paths
    corners = np.arange(len(mesh.triangles) * 3)
    flat = mesh.triangles.ravel()
    far = shortest.graph.diagonal_end
    interior = far >= 0
    p, q = mesh.vertices[flat], mesh.vertices[np.where(interior, far, 0)]
    a = mesh.vertices[flat[3 * (corners // 3) + (corners + 1) % 3]]
    b = mesh.vertices[flat[3 * (corners // 3) + (corners + 2) % 3]]

    def cross(u, v):
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    # convex at the shared edge a b: p and q on either side of it, a and b on either side of p q
    convex = interior & (cross(b - a, p - a) * cross(b - a, q - a) < 0) & (cross(q - p, a - p) * cross(q - p, b - p) < 0)
    assert convex.sum() > 10 and (interior & ~convex).sum() > 0
    assert np.allclose(shortest.graph.diagonal_length[convex], np.linalg.norm(p - q, axis=1)[convex], rtol=1e-12, atol=0)
    assert np.all(np.isinf(shortest.graph.diagonal_length[~convex]))
    ends = mesh.at_vertices([0, len(mesh.vertices) - 1])
    assert shortest.path(*ends).length == pytest.approx(float(np.linalg.norm(np.diff(mesh.positions(ends), axis=0))), rel=1e-12)


def test_a_warm_start_sleeve_loses_its_loops():
    """A sleeve that comes back to a triangle has the stretch between the two visits cut out:
    every triangle once, in the order of first visits that survive."""
    from manifolds.mesh.locally import _without_loops
    assert _without_loops([1, 2, 3, 2, 4, 5, 6, 4, 7]) == [1, 2, 4, 7]
    assert _without_loops([1, 1, 2, 1, 3]) == [1, 3]
    assert _without_loops([5, 6, 7, 8]) == [5, 6, 7, 8]


def _locally_shortest_on_a_rough_sphere(seed, count):
    """A rough sphere's ShortestPaths and `count` locally shortest paths on it between seeded
    vertex pairs, each tightened from its graph search (as `_locally_shortest` returns them)."""
    vertices, faces = icosphere(4)
    paths = ShortestPaths(MeshSurface(noisy(vertices, 0.02), faces))
    rng = np.random.default_rng(seed)
    found = []
    for _ in range(count):
        source, target = paths.mesh.at_vertices(rng.choice(len(vertices), 2, replace=False))
        found.append(paths.locally.tighten(paths.graph.initial_sleeve(source, target), source, target))
    return paths, found


def _check_lent_layout(paths, changed, like, source, target, scale):
    """`changed` laid out with `like` lent is its fresh layout up to a rigid motion (the lent one
    keeps the old sleeve's frame), to 1e-12 of `scale`, with the same gates; along a run of
    gates a vertex keeps the very same coordinates, as the funnel needs; and the funnel's path
    from `source` to `target` through it bends at the fresh one's vertices."""
    from manifolds.mesh.sleeve import _in_plane
    fresh, fresh_portals = paths.layout.unfold(changed)
    lent, lent_portals = paths.layout.unfold(changed, like=like)
    turn = (fresh[0][1] - fresh[0][0]) / (lent[0][1] - lent[0][0])
    assert abs(turn) == pytest.approx(1, rel=1e-12)
    moved = turn * (np.array(lent) - lent[0][0]) + fresh[0][0]
    assert np.abs(moved - np.array(fresh)).max() <= 1e-12 * scale
    assert [g[:2] for g in lent_portals.gates] == [g[:2] for g in fresh_portals.gates]
    ends = lent_portals.ends[..., 0] + 1j * lent_portals.ends[..., 1]
    fresh_ends = fresh_portals.ends[..., 0] + 1j * fresh_portals.ends[..., 1]
    assert np.abs(turn * (ends - lent[0][0]) + fresh[0][0] - fresh_ends).max() <= 1e-12 * scale
    for before, after in zip(lent_portals.gates[:-1], lent_portals.gates[1:]):
        for side in (0, 1):
            if before[side] == after[side]:
                assert before[2 + side] == after[2 + side]
    lent_path, fresh_path = (paths.layout.funnel(_in_plane(source, layout[0]), _in_plane(target, layout[-1]), gates)
                             for layout, gates in ((lent, lent_portals), (fresh, fresh_portals)))
    assert [v for _, v, _ in lent_path] == [v for _, v, _ in fresh_path]
    return lent


def test_a_sleeve_laid_out_from_one_before_is_laid_out_as_afresh():
    """On a rough sphere, sleeves laid out with the layout of a path's sleeve lent
    (`_check_lent_layout`): rerouted round a bend (its run of triangles swapped for the other
    way round the vertex: the head kept as it is, the tail moved rigidly), and joined to new
    triangles at both ends as a warm start is (the old sleeve kept as it is, the joins laid out
    backwards and forwards from it)."""
    paths, found = _locally_shortest_on_a_rough_sphere(21, 12)
    mesh = paths.mesh
    twin = mesh.topology.twin
    rerouted = joined = 0
    for length, sleeve, corners, portals, path, source, target in found:
        like = (sleeve, corners, portals)
        rows = mesh.triangles[sleeve].tolist()
        for k in range(1, len(path) - 1):
            first, last = _run_at(rows, path[k][1], path[k][2])
            way = paths.locally.way_round(sleeve, first, last, path[k][1])
            if way is None or first == 0 or last == len(sleeve) - 1:
                continue
            lent = _check_lent_layout(paths, paths.locally.replaced(sleeve, [(first, last, way)]), like, source, target, length)
            assert lent[:first] == corners[:first]
            rerouted += 1
        # two new triangles before the start, one after the end
        before = [t for t in (twin[3 * sleeve[0]:3 * sleeve[0] + 3] // 3).tolist() if t not in sleeve][:1]
        before += [t for t in (twin[3 * before[0]:3 * before[0] + 3] // 3).tolist() if t not in sleeve + before][:1]
        after = [t for t in (twin[3 * sleeve[-1]:3 * sleeve[-1] + 3] // 3).tolist() if t not in sleeve + before][:1]
        changed = before[::-1] + sleeve + after
        centre = np.array([1.0, 1.0, 1.0]) / 3
        lent = _check_lent_layout(paths, changed, like, np.concatenate([[changed[0]], centre]),
                                  np.concatenate([[changed[-1]], centre]), length)
        assert lent[2:2 + len(sleeve)] == corners
        joined += 1
    assert rerouted > 20 and joined == 12


pygeodesic = pytest.importorskip("pygeodesic.geodesic")


@pytest.mark.parametrize("name, build", [
    ("torus", lambda: torus()),
    ("bumpy patch with boundary", lambda: bumpy_patch()),
    ("Suzanne, subdivided", suzanne),
])
def test_lengths_agree_with_exact_mmp_geodesics(name, build):
    """For 200 random vertex pairs anywhere on the mesh, each path within 1e-9 relative of the
    exact MMP distance (both exact methods; rounding alone parts them)."""
    vertices, triangles = build()
    mesh = MeshSurface(vertices, triangles)
    exact = pygeodesic.PyGeodesicAlgorithmExact(mesh.vertices, mesh.triangles)
    paths = ShortestPaths(mesh)
    input_of = np.zeros(len(mesh.vertices), dtype=np.int64)
    input_of[mesh.input_vertex] = np.arange(len(vertices))
    main = np.bincount(mesh.component).argmax()
    candidates = np.unique(mesh.triangles[mesh.component == main])
    rng = np.random.default_rng(20130610)
    errors = []
    for _ in range(200):
        i, j = rng.choice(candidates, 2, replace=False)
        distance, _ = exact.geodesicDistance(int(i), int(j))
        a, b = mesh.at_vertices(input_of[[i, j]])
        errors.append((paths.path(a, b).length - distance) / distance)
    assert np.abs(errors).max() < 1e-9


def test_paths_cross_zero_area_faces_and_return_a_surface_polyline():
    """A flat plate with a vertex on the middle of an edge (a zero-area triangle between them):
    the straight path across it is unchanged, finite, and its polyline lies on the surface."""
    vertices = np.array([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0], [1, 1, 0]], dtype=float)
    # the lower triangle is split at vertex 4 on the diagonal; (0, 4, 2) fills the T-junction
    triangles = [(0, 1, 4), (1, 2, 4), (0, 4, 2), (0, 2, 3)]
    mesh = MeshSurface(vertices, triangles)
    assert mesh.area.min() == 0
    (a, b), _ = mesh.closest_points([[1.7, 0.2, 0], [0.2, 1.5, 0]])
    path = ShortestPaths(mesh).path(a, b)
    assert path.length == pytest.approx(math.hypot(1.5, 1.3), rel=1e-12)
    check_pieces(mesh, path)
    polyline = mesh.positions(path.points())
    assert np.all(np.isfinite(polyline)) and np.abs(polyline[:, 2]).max() == 0
    assert np.abs(polyline[0] - [1.7, 0.2, 0]).max() < 1e-15 and np.abs(polyline[-1] - [0.2, 1.5, 0]).max() < 1e-15
