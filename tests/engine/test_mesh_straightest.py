"""Straightest geodesics (exp), log in the frame of its base point, and the tangent projection."""

import math

import numpy as np
import pytest

from manifolds.mesh import MeshSurface
from meshes import bumpy_patch, icosphere, noisy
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
    walks along that path."""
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
