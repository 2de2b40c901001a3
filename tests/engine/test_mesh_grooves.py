"""Grooves (manifolds/mesh/grooves.py): the level lines of the distance from a curve that a groove
cuts in, and the sinking by a profile of that distance."""

import numpy as np
import pytest

from manifolds.errors import ManifoldError
from manifolds.mesh import MeshSurface
from manifolds.mesh.cut import cut
from manifolds.mesh.grooves import PROFILES, distances_after_cut, level_lines, sink
from manifolds.mesh.polygons import Polygons
from manifolds.mesh.tracks import trace
from meshes import torus
from test_mesh_cut import grid

#: Distances along a straight curve are linear along every edge beside it: level lines exact to
#: rounding there (relative to the mesh's size).
LINEAR = 1e-9


def plane(n=20):
    vertices, faces = grid(n)
    vertices[:, :2] = 4.0 * vertices[:, :2] - 2.0
    return Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)


def straight_curve(surface, a, b, count=6):
    points, _ = surface.closest_points(a + np.linspace(0, 1, count)[:, None] * (b - a))
    return points


def to_segment(positions, a, b):
    """(distance to the segment a–b, parameter along it) of each position."""
    s = (positions - a) @ (b - a) / ((b - a) @ (b - a))
    return np.linalg.norm(a + np.clip(s, 0, 1)[:, None] * (b - a) - positions, axis=1), s


A, B = np.array([-1.2, -0.26, 0.0]), np.array([1.4, 0.42, 0.0])


@pytest.mark.parametrize("profile", list(PROFILES))
def test_level_lines_of_a_straight_curve_lie_at_their_levels(profile):
    polygons, surface = plane()
    width = 0.2
    lines, levels, distance = level_lines(polygons, surface, [trace(surface, straight_curve(surface, A, B))], width,
                                          profile)
    assert sorted(set(levels.tolist())) == [f * 0.5 * width for f in PROFILES[profile][0]]
    for line, level in zip(lines, levels):
        assert line.closed                                           # round an open curve: one loop each
        found, s = to_segment(surface.positions(line.nodes), A, B)
        side = (s > 0.15) & (s < 0.85)                               # an edge away from the ends
        assert side.sum() >= 10 and np.abs(found[side] - level).max() < LINEAR * surface.scale
    assert len(lines) == len(PROFILES[profile][0])
    exact, _ = to_segment(polygons.vertices, A, B)
    known = np.isfinite(distance)
    assert np.abs(distance[known] - exact[known]).max() < LINEAR * surface.scale
    assert np.all(np.isfinite(distance[exact < 0.5 * width]))


def test_a_closed_curve_round_a_torus_has_a_level_line_on_each_side():
    vertices, faces = torus(48, 24)
    polygons, surface = Polygons.from_faces(vertices, faces), MeshSurface(vertices, faces)
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = np.stack([1.4 * np.cos(angles), 1.4 * np.sin(angles), 0 * angles], axis=1)    # the outer equator
    points, _ = surface.closest_points(ring)
    lines, levels, _ = level_lines(polygons, surface, [trace(surface, points, closed=True)], 0.3, "V")
    assert len(lines) == 2 and all(line.closed for line in lines)
    heights = [surface.positions(line.nodes)[:, 2] for line in lines]
    assert sorted(np.sign([h.mean() for h in heights]).tolist()) == [-1.0, 1.0]          # above and below


@pytest.mark.parametrize("profile", list(PROFILES))
def test_the_groove_sinks_each_vertex_by_its_profile(profile):
    polygons, surface = plane()
    width, depth = 0.2, 0.05
    curves = [trace(surface, straight_curve(surface, A, B))]
    lines, levels, distance = level_lines(polygons, surface, curves, width, profile)
    result = cut(polygons, surface, curves, guides=lines)
    after = distances_after_cut(result, distance, 1, levels)
    positions = result.vertices(polygons.vertices)
    exact, s = to_segment(positions, A, B)
    side = (s > 0.15) & (s < 0.85)
    known = side & (after < 1.0)                                     # the band's vertices (the rest: far)
    assert known.sum() > 50 and np.abs(after[known] - exact[known]).max() < LINEAR * surface.scale
    assert np.all(after[result.chains[0]] == 0.0)
    for chain, level in zip(result.chains[1:], levels):
        new = chain[chain >= len(polygons.vertices)]
        assert np.all(after[new] == level)
    moved = sink(positions, result.polygons, after, width, depth, profile)
    x = np.minimum(after, width) / (0.5 * width)
    x = np.minimum(x, 1.0)
    expected = -depth * PROFILES[profile][1](x)
    assert np.allclose(moved[:, 2], expected, rtol=0, atol=1e-12) and np.all(moved[:, :2] == 0)   # along +z


def test_bad_grooves_are_errors():
    polygons, surface = plane(4)
    curves = [trace(surface, straight_curve(surface, A, B))]
    with pytest.raises(ManifoldError, match="width"):
        level_lines(polygons, surface, curves, 0.0)
    with pytest.raises(ManifoldError, match="profile"):
        level_lines(polygons, surface, curves, 0.1, "SQUARE")
