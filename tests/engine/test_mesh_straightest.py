"""Straightest geodesics (exp), log in the frame of its base point, and the tangent projection."""

import math

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface
from meshes import bumpy_patch, icosphere, noisy, torus
from real_data import load
from test_mesh_geodesics import grid
from test_mesh_surface import cube


def test_straightest_geodesic_on_a_developable_strip_is_straight_in_the_unfolding():
    """A planar strip folded three times (a developable surface): walking across the folds
    ends where the straight line of the unfolded strip ends."""
    vertices, faces = grid(12, 3.0, keep=lambda i, j: j < 2)     # 3 × 0.5 strip along x
    folded = vertices.copy()
    x = vertices[:, 0]
    # fold at x = 1 and x = 2 by 60° about lines parallel to y (isometric: keeps arc length in x)
    angle = math.radians(60)
    seg1 = np.clip(x, 0, 1)
    seg2 = np.clip(x - 1, 0, 1)
    seg3 = np.clip(x - 2, 0, 1)
    folded[:, 0] = seg1 + seg2 * math.cos(angle) + seg3
    folded[:, 2] = seg2 * math.sin(angle)
    mesh = MeshSurface(folded, faces)
    (start,), _ = mesh.closest_points([[0.1, 0.05, 0.0]])
    direction = np.array([math.cos(0.1), math.sin(0.1), 0.0])
    length = 2.6
    trace = mesh.straightest.trace(start, length * direction)
    end_x = 0.1 + length * math.cos(0.1)            # in the unfolding
    end_y = 0.05 + length * math.sin(0.1)
    expected = [1 + math.cos(angle) + (end_x - 2), end_y, math.sin(angle)]
    assert not trace.hit_boundary and trace.travelled == pytest.approx(length, rel=1e-12)
    assert np.abs(mesh.positions(trace.point) - expected).max() < 1e-12


def test_through_a_cube_corner_the_angle_is_split_in_half():
    """From the centre of the top face towards a corner (total angle 3π/2): the incoming ray is
    at 45° inside the top face, so the outgoing one is 135° further round: straight down the
    vertical edge."""
    vertices, quads = cube()
    mesh = MeshSurface(vertices, quads)
    (start,), _ = mesh.closest_points([[0.5, 0.5, 1.0]])
    length = math.sqrt(0.5) + 0.5
    vector = mesh._into_frame(start, int(start[0]), np.array([1.0, 1.0, 0.0]) / math.sqrt(2)) * length
    trace = mesh.straightest.trace(start, vector)
    assert np.abs(mesh.positions(trace.point) - [1.0, 1.0, 0.5]).max() < 1e-12
    assert abs(trace.direction @ [0, 0, -1.0]) == pytest.approx(1.0, abs=1e-12)


def test_walk_stops_at_the_boundary_and_says_so():
    mesh = MeshSurface(*grid(4))
    (start,), _ = mesh.closest_points([[0.5, 0.5, 0]])
    trace = mesh.straightest.trace(start, np.array([2.0, 0.0, 0.0]))
    assert trace.hit_boundary and trace.travelled == pytest.approx(0.5, rel=1e-12)
    assert np.abs(mesh.positions(trace.point) - [1.0, 0.5, 0]).max() < 1e-12


def test_exp_after_log_returns_to_the_end_point():
    """Where the shortest path passes no vertex, it is also the straightest one."""
    mesh = MeshSurface(noisy(icosphere(3)[0], 0.01), icosphere(3)[1])
    rng = np.random.default_rng(9)
    x = mesh.random(rng, 12)
    for a in x:
        b_position = mesh.positions(a) + 0.15 * rng.normal(size=3)
        (b,), _ = mesh.closest_points(b_position[None])
        path = mesh.path(a, b)
        v = mesh.log(a, b)
        assert np.linalg.norm(v) == pytest.approx(path.length, rel=1e-12)
        back = mesh.exp(a, v)
        assert np.abs(mesh.positions(back) - mesh.positions(b)).max() < 1e-9


def test_log_at_a_vertex_uses_the_polar_map():
    """At a vertex the tangent vector of the shortest path, read back through the polar map,
    walks along that path (here it passes no other vertex)."""
    mesh = MeshSurface(*bumpy_patch())
    a, b = mesh.at_vertices(np.array([150, 160]))
    v = mesh.log(a, b)
    back = mesh.exp(a, v)
    assert np.abs(mesh.positions(back) - mesh.positions(b)).max() < 1e-9


def test_tangent_projection_pair_inverts_itself():
    """g(x, y) is the tangent-plane projection of y − x, and f(x, g(x, y)) = y for nearby
    points, where the surface is a graph over x's tangent plane."""
    mesh = MeshSurface(*bumpy_patch())
    rng = np.random.default_rng(3)
    x = mesh.random(rng, 10)
    targets = mesh.positions(x) + 0.1 * rng.normal(size=(10, 3))
    y, _ = mesh.closest_points(targets)
    g = mesh.tangent_projection_log(x, y)
    normals = mesh.normal[x[:, 0].astype(int)]
    assert np.abs(np.sum(g * normals, axis=1)).max() < 1e-12
    assert np.abs(mesh.positions(mesh.tangent_projection_exp(x, g)) - mesh.positions(y)).max() < 1e-12
    assert np.abs(mesh.positions(mesh.tangent_projection_exp(x, 0 * g)) - mesh.positions(x)).max() < 1e-12


def NOISY():
    return noisy(icosphere(3)[0], 0.02), icosphere(3)[1]


def SCAN():
    return load("bunny10k_textured.obj")


@pytest.mark.parametrize("build", [NOISY, torus, bumpy_patch, SCAN], ids=["noisy icosphere", "torus", "bumpy patch",
                                                                        "bunny scan"])
def test_straightest_log_is_the_inverse_of_exp(build):
    """exp(x, log(x, y)) = y to 1e-9 of the distance, with log the straightest one (shooting),
    wherever a straightest geodesic from x reaches y: from inside triangles, from vertices and
    from edges; where none does, log says that y lies in a vertex's shadow. On these meshes most
    pairs are reached, on the scan some by a direction other than the shortest path's (which
    misses where that path bends at a vertex)."""
    mesh = MeshSurface(*build())
    rng = np.random.default_rng(31)
    sources = mesh.random(rng, 30)
    sources[::3, 1:] = [1.0, 0.0, 0.0]                  # at a vertex
    sources[1::3, 1:] = [0.5, 0.0, 0.5]                 # on an edge
    offsets = rng.normal(size=(30, 3))
    offsets *= mesh.scale * rng.uniform(0.02, 0.12, size=(30, 1)) / np.linalg.norm(offsets, axis=1, keepdims=True)
    targets, _ = mesh.closest_points(mesh.positions(sources) + offsets)
    reached = aimed_elsewhere = 0
    for a, b in zip(sources, targets):
        if mesh.component[int(a[0])] != mesh.component[int(b[0])]:
            continue
        try:
            v = mesh.straightest_log(a, b)
        except mf.ManifoldError as error:
            assert "shadow" in str(error) or "beyond the boundary" in str(error)
            continue
        distance = float(np.linalg.norm(mesh.positions(a) - mesh.positions(b)))
        assert np.abs(mesh.positions(mesh.exp(a, v)) - mesh.positions(b)).max() <= 1e-9 * max(distance, 1e-3)
        reached += 1
        shortest = mesh.log(a, b)
        aimed_elsewhere += np.linalg.norm(v - shortest) > 1e-6 * np.linalg.norm(shortest)
    assert reached >= 20 and (aimed_elsewhere >= 1 or build is not SCAN), (reached, aimed_elsewhere)


def test_the_straightest_segment_gives_its_end_points_as_given():
    """Φ_0(x, y) = x and Φ_1(x, y) = y bit for bit (Definition 1), and the points between lie on
    the walk from x towards y."""
    mesh = MeshSurface(noisy(icosphere(3)[0], 0.02), icosphere(3)[1])
    rng = np.random.default_rng(2)
    x = mesh.random(rng, 6)
    y, _ = mesh.closest_points(mesh.positions(x) + 0.1 * rng.normal(size=(6, 3)))
    t = np.array([0.0, 0.25, 1.0])
    points = mesh.straightest_geodesic(x[:, None], y[:, None], t)
    assert points[:, 0].tobytes() == x.tobytes() and points[:, 2].tobytes() == y.tobytes()
    for a, b, middle in zip(x, y, points[:, 1]):
        walked = mesh.exp(a, 0.25 * mesh.straightest_log(a, b))
        assert np.abs(mesh.positions(walked) - mesh.positions(middle)).max() < 1e-12


def test_a_walk_from_a_boundary_corner_runs_along_the_boundary_edge():
    """From the corner (0, 0) of a flat grid along the boundary edge towards (1, 0): the walk runs
    along it (it used to stop at once, reporting the boundary at distance 0) and stops at the far
    corner, a boundary vertex; half as far, it ends on the edge."""
    mesh = MeshSurface(*grid(4))
    (corner,), _ = mesh.closest_points([[0.0, 0.0, 0.0]])
    along = mesh.straightest.trace(corner, mesh._into_frame(corner, int(corner[0]), np.array([1.0, 0, 0])) * 0.6)
    assert not along.hit_boundary and along.travelled == pytest.approx(0.6, rel=1e-12)
    assert np.abs(mesh.positions(along.point) - [0.6, 0.0, 0.0]).max() < 1e-12
    beyond = mesh.straightest.trace(corner, mesh._into_frame(corner, int(corner[0]), np.array([1.0, 0, 0])) * 1.5)
    assert beyond.hit_boundary and beyond.travelled == pytest.approx(1.0, rel=1e-12)


def test_a_walk_across_a_sliver_does_not_stall():
    """A flat grid with one vertex moved to within 1e-9 of an edge of its star: a walk across the
    thin triangle beside that edge goes on straight to its full length."""
    n = 8
    vertices, triangles = grid(n)
    moved = 4 * (n + 1) + 4
    vertices[moved, :2] = np.array([4.5, 3.5]) / n + 1e-9 * np.array([-1.0, 1.0]) / math.sqrt(2)
    mesh = MeshSurface(vertices, triangles)
    (start,), _ = mesh.closest_points([[0.40, 0.55, 0.0]])
    heading = np.array([0.35, -0.10, 0.0])
    trace = mesh.straightest.trace(start, heading)
    assert not trace.hit_boundary and trace.travelled == pytest.approx(np.linalg.norm(heading), rel=1e-12)
    assert np.abs(mesh.positions(trace.point) - [0.75, 0.45, 0.0]).max() < 1e-12


def test_a_target_in_a_saddles_shadow_is_said_to_be_unreachable():
    """On a saddle z = x² − y² (its centre vertex's angle sum above 2π), rays from a point that
    pass the centre just on one side or the other leave it apart by Θ − 2π: a target straight
    behind the centre, off the one ray through it (Θ/2 round), is reached by no straightest
    geodesic, and log says so; a target beside the shadow is reached."""
    n = 10
    x, y = np.meshgrid(np.linspace(-1, 1, n + 1), np.linspace(-1, 1, n + 1), indexing="ij")
    vertices = np.stack([x.ravel(), y.ravel(), 1.5 * (x.ravel() ** 2 - y.ravel() ** 2)], axis=1)
    index = lambda i, j: i * (n + 1) + j
    triangles = [(index(i, j), index(i + 1, j), index(i + 1, j + 1)) for i in range(n) for j in range(n)]
    triangles += [(index(i, j), index(i + 1, j + 1), index(i, j + 1)) for i in range(n) for j in range(n)]
    mesh = MeshSurface(vertices, np.array(triangles))
    centre = mesh.input_vertex[index(5, 5)]
    assert mesh.angle_sum[centre] > 2 * np.pi + 0.2
    (a,), _ = mesh.closest_points([[-0.55, 0.05, 1.5 * (0.55 ** 2 - 0.05 ** 2)]])
    (behind,), _ = mesh.closest_points([[0.55, -0.02, 1.5 * (0.55 ** 2 - 0.02 ** 2)]])
    with pytest.raises(mf.ManifoldError, match="shadow"):
        mesh.straightest_log(a, behind)
    (beside,), _ = mesh.closest_points([[0.5, 0.6, 1.5 * (0.5 ** 2 - 0.6 ** 2)]])
    v = mesh.straightest_log(a, beside)
    assert np.abs(mesh.positions(mesh.exp(a, v)) - mesh.positions(beside)).max() < 1e-9


def test_tangent_directions_fan_out_in_the_triangle_plane():
    """The fan of Fig. 4: unit vectors in the plane of x's triangle at the angles asked, the first
    along the triangle's first edge; walking them on a flat grid goes straight at those angles."""
    surface = MeshSurface(*icosphere(2))
    rng = np.random.default_rng(3)
    x = surface.random(rng)
    angles = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
    fan = surface.tangent_directions(x, angles)
    triangle = int(x[0])
    first = surface.vertices[surface.triangles[triangle, 1]] - surface.vertices[surface.triangles[triangle, 0]]
    assert np.allclose(np.linalg.norm(fan, axis=1), 1.0, atol=1e-12)
    assert np.allclose(fan @ surface.normal[triangle], 0.0, atol=1e-12)
    assert np.allclose(fan[0], first / np.linalg.norm(first), atol=1e-12)
    turns = np.arctan2(np.cross(fan[0], fan) @ surface.normal[triangle], fan @ fan[0])
    assert np.allclose(np.mod(turns, 2 * np.pi), angles, atol=1e-12)      # counter-clockwise about the normal
    flat = MeshSurface(*grid(6))
    centre = flat.closest_points(np.array([0.5, 0.5, 0.0]))[0][0]
    ends = flat.positions(flat.exp(np.broadcast_to(centre, (12, 4)), 0.3 * flat.tangent_directions(centre, angles)))
    start = flat.positions(centre)
    walked = ends - start
    assert np.allclose(np.linalg.norm(walked, axis=1), 0.3, atol=1e-12)
    assert np.allclose(np.mod(np.arctan2(walked[:, 1], walked[:, 0]) - np.arctan2(walked[0, 1], walked[0, 0]),
                              2 * np.pi), angles, atol=1e-9)
    with pytest.raises(mf.ManifoldError, match="angles: contains NaN"):
        surface.tangent_directions(x, [0.0, np.nan])


def test_straightest_path_is_the_walk_of_exp_as_a_polyline():
    """straightest_path(x, v): starts at x, ends at exp(x, v), one point per triangle entered; its
    length is |v| (the walk is straight in its unfolding, so the 3D polyline within each triangle
    is exact); every point lies on the walk (the walk of a shorter vector ends there); on a flat
    grid the points are collinear."""
    surface = MeshSurface(noisy(icosphere(3)[0], 0.02), icosphere(3)[1])
    rng = np.random.default_rng(11)
    for _ in range(5):
        x = surface.random(rng)
        v = 1.3 * surface.tangent_directions(x, [rng.uniform(0, 2 * np.pi)])[0]
        points = surface.straightest_path(x, v)
        trace = surface.straightest.trace(x, v)
        assert np.array_equal(points[0], x) and np.allclose(points[-1], surface.exp(x, v), atol=1e-12)
        assert len(points) == len(trace.triangles) + 1
        assert points[1:-1, 0].tolist() == trace.triangles[1:]
        positions = surface.positions(points)
        steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
        assert steps.sum() == pytest.approx(1.3, rel=1e-9)
        lengths = np.concatenate([[0.0], np.cumsum(steps)])
        for k in (3, len(points) // 2):
            assert np.allclose(surface.positions(surface.exp(x, v * lengths[k] / 1.3)), positions[k], atol=1e-9)
    flat = MeshSurface(*grid(6))
    centre = flat.closest_points(np.array([0.21, 0.33, 0.0]))[0][0]
    path = flat.positions(flat.straightest_path(centre, np.array([0.5, 0.4, 0.0])))
    direction = np.array([0.5, 0.4, 0.0]) / np.linalg.norm([0.5, 0.4, 0.0])
    offsets = path - path[0]
    assert np.allclose(offsets - (offsets @ direction)[:, None] * direction, 0.0, atol=1e-12)
    assert len(path) > 4
    with pytest.raises(mf.ManifoldError, match="one vector"):
        flat.straightest_path(centre, np.zeros((2, 3)))


@pytest.mark.parametrize("degrees", [0, 45, 90, 135, 180, 225, 270, 315])
def test_walks_from_a_vertex_along_the_edges_of_a_float32_grid_stay_straight(degrees):
    """From a vertex of a triangulated grid whose coordinates went through float32 (as Blender's
    do), walks along grid edges and diagonals pass every vertex on their way: rounding puts the
    ray's exit from a triangle a hair before the vertex it ends at, and slipping past the vertex
    into the wrong triangle turned the walk by 45°."""
    n = 21
    xs = np.linspace(-2.0, 2.0, n).astype(np.float32).astype(np.float64)
    vertices = np.array([(x, y, 0.0) for y in xs for x in xs])
    faces = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1) for j in range(n - 1) for i in range(n - 1)]
    faces += [(j * n + i, (j + 1) * n + i + 1, (j + 1) * n + i) for j in range(n - 1) for i in range(n - 1)]
    mesh = MeshSurface(vertices, np.array(faces))
    (start,), _ = mesh.closest_points([[0.0, 0.0, 0.0]])
    angle = math.radians(degrees)
    target = np.array([math.cos(angle), math.sin(angle), 0.0])
    tangent = mesh.log(start, mesh.closest_points([target])[0][0])
    end = mesh.positions(mesh.exp(start, tangent)[None])[0]
    # float32 coordinates: the grid is flat and straight to about 1e-7 of its size
    np.testing.assert_allclose(end, target, atol=1e-6)
