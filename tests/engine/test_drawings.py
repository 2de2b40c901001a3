"""Drawings onto surfaces: SVG path data and documents read into Bézier segments
(manifolds/svg_paths.py), and mapped through the exponential map at an anchor as de Casteljau
curves on the mesh (manifolds/mesh/drawings.py)."""

import math

import numpy as np
import pytest

from manifolds.errors import ManifoldError
from manifolds.mesh import MeshSurface
from manifolds.mesh.drawings import Placement, angle_of, map_drawing, map_points
from manifolds.svg_paths import arc_segments, bounds, parse_path, read_svg
from meshes import icosphere


def plane(n=12, low=-1.0, high=2.0):
    x, y = np.meshgrid(np.linspace(low, high, n + 1), np.linspace(low, high, n + 1), indexing="ij")
    vertices = np.stack([x, y, np.zeros_like(x)], axis=-1).reshape(-1, 3)
    at = lambda i, j: i * (n + 1) + j
    faces = [f for i in range(n) for j in range(n)
             for f in ([at(i, j), at(i + 1, j), at(i + 1, j + 1)], [at(i, j), at(i + 1, j + 1), at(i, j + 1)])]
    return MeshSurface(vertices, np.array(faces))


def along_x(surface, anchor):
    """The rotation that turns the anchor triangle's first edge onto the world's x axis."""
    corners = surface.vertices[surface.triangles[int(anchor[0])]]
    edge = corners[1] - corners[0]
    return -math.atan2(edge[1], edge[0])


def cubic(segment, t):
    t = np.asarray(t)[:, None]
    p0, p1, p2, p3 = segment
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t ** 2 * p2 + t ** 3 * p3


def test_path_data_of_every_command():
    strokes = parse_path("M 0 0 L 1 0 h 1 v 1 H 0 V 2 C 0 3 1 3 1 2 s 1 -1 1 0 Q 3 1 3 0 t 1 0 "
                         "A 1 1 0 0 1 6 0 z m 10 10 l 1 1")
    assert len(strokes) == 2 and strokes[0].closed and not strokes[1].closed
    segments = strokes[0].segments
    assert [len(s) - 1 for s in segments[:9]] == [1, 1, 1, 1, 1, 3, 3, 2, 2]
    for a, b in zip(segments[:-1], segments[1:]):                  # end to end
        assert np.array_equal(a[-1], b[0])
    assert np.allclose(segments[6][1], 2 * segments[5][3] - segments[5][2])   # S mirrors C's handle
    assert np.allclose(segments[8][1], 2 * segments[7][2] - segments[7][1])   # T mirrors Q's
    assert np.allclose(segments[-1][-1], [0, 0])                    # Z back to the start
    assert np.allclose(strokes[1].segments[0], [[10, 10], [11, 11]])


def test_arcs_are_cubics_on_the_ellipse():
    pieces = arc_segments([1, 0], 1, 1, 0, True, True, [0, -1])   # 270° of the unit circle
    assert len(pieces) == 3
    t = np.linspace(0, 1, 33)
    radii = np.concatenate([np.linalg.norm(cubic(p, t), axis=1) for p in pieces])
    assert np.abs(radii - 1).max() < 3e-4
    rotated = arc_segments([2, 0], 2, 1, 90, False, True, [0, 1])  # an ellipse turned by 90°
    points = np.concatenate([cubic(p, t) for p in rotated])
    centre = (points.max(axis=0) + points.min(axis=0)) / 2
    assert np.allclose(rotated[0][0], [2, 0]) and np.allclose(rotated[-1][-1], [0, 1])
    assert points.shape[1] == 2 and np.isfinite(points).all() and centre.shape == (2,)


def test_svg_documents_shapes_and_transforms():
    text = """<svg xmlns="http://www.w3.org/2000/svg">
      <g transform="translate(10, 0)"><rect x="0" y="0" width="2" height="1"/></g>
      <circle cx="0" cy="0" r="1" transform="scale(2)"/>
      <polyline points="0,0 1,1 2,0"/></svg>"""
    strokes = read_svg(text)
    assert len(strokes) == 3 and strokes[0].closed and strokes[1].closed and not strokes[2].closed
    low, high = bounds(strokes[:1])
    assert np.allclose(low, [10, -1]) and np.allclose(high, [12, 0])    # y up
    t = np.linspace(0, 1, 9)
    radii = np.concatenate([np.linalg.norm(cubic(s, t), axis=1) for s in strokes[1].segments])
    assert np.abs(radii - 2).max() < 2 * 3e-4
    with pytest.raises(ManifoldError, match="not an SVG"):
        read_svg("<svg")
    with pytest.raises(ManifoldError, match="no paths"):
        read_svg('<svg xmlns="http://www.w3.org/2000/svg"></svg>')
    with pytest.raises(ManifoldError, match="cannot read"):
        parse_path("M 0 0 L 1 x")


SVG = '<svg xmlns="http://www.w3.org/2000/svg">{}</svg>'


def control_points(strokes):
    return np.concatenate([s for stroke in strokes for s in stroke.segments])


def test_svg_files_as_editors_write_them():
    """Minified arc flags, lengths with units, what SVG does not draw, skews, rounded rectangles,
    and bytes in the encoding the file declares."""
    spaced, compact = parse_path("M 0 0 a 5 5 0 1 0 5 5"), parse_path("M0 0a5,5 0 105,5")
    assert np.array_equal(control_points(spaced), control_points(compact))
    assert np.allclose(control_points(read_svg(SVG.format('<rect width="1in" height="2.54cm"/>'))).max(axis=0),
                       [96, 0]) and np.allclose(control_points(read_svg(SVG.format('<rect width="1in" height="2.54cm"/>'
                                                                                    ))).min(axis=0), [0, -96])
    hidden = SVG.format('<defs><path d="M 0 0 L 100 0"/></defs><path d="M 0 0 L 1 0" display="none"/>'
                        '<g style="fill: red; display: none"><path d="M 0 0 L 50 0"/></g><path d="M 0 0 L 2 0"/>')
    (shown,) = read_svg(hidden)
    assert np.allclose(control_points([shown]), [[0, 0], [2, 0]])
    (skewed,) = read_svg(SVG.format('<path d="M 0 1 L 0 2" transform="skewX(45)"/>'))
    assert np.allclose(control_points([skewed]), [[1, -1], [2, -2]])
    (rounded,) = read_svg(SVG.format('<rect width="4" height="2" rx="1"/>'))
    points = control_points([rounded])
    assert len(rounded.segments) > 4 and not np.any(np.all(np.isclose(points, [4, -2]), axis=1))   # no sharp corner
    declared = b'<?xml version="1.0" encoding="ISO-8859-1"?>' + SVG.format('<!-- caf\xe9 --><path d="M 0 0 L 1 0"/>'
                                                                            ).encode("latin-1")
    assert len(read_svg(declared)) == 1
    with pytest.raises(ManifoldError, match="not an SVG"):
        read_svg(SVG.format('<!-- caf\xe9 --><path d="M 0 0 L 1 0"/>').encode("latin-1"))        # not UTF-8
    for bad, match in (('<path d="M 0 0 L 1e400 1"/>', "too large"), ('<path d="M 0 0 L 1 1" transform="rotate(30"/>',
                       "transform"), ('<rect width="10%" height="1"/>', "length")):
        with pytest.raises(ManifoldError, match=match):
            read_svg(SVG.format(bad))


def test_a_unit_square_on_a_plane_maps_to_itself():
    surface = plane()
    anchor = surface.closest_points(np.array([[0.1234, 0.2345, 0.0]]))[0][0]
    placement = Placement(rotation=along_x(surface, anchor))
    strokes = parse_path("M 0 0 L 1 0 L 1 1 L 0 1 Z")
    (points, closed), = map_drawing(surface, anchor, strokes, placement, samples=5)
    origin = surface.positions(anchor)
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    corners = surface.positions(points[::4])
    assert closed and np.abs(corners[:, :2] - origin[:2] - square).max() < 1e-9
    on_sides = surface.positions(points)[:, :2] - origin[:2]
    distance_to_square = np.minimum.reduce([np.abs(on_sides[:, 1]), np.abs(on_sides[:, 0] - 1),
                                            np.abs(on_sides[:, 1] - 1), np.abs(on_sides[:, 0])])
    assert distance_to_square.max() < 1e-9                          # straight along the sides
    scaled = map_points(surface, anchor, square[:4], Placement((0.5, 0.5), placement.rotation, 0.5))
    assert np.abs(surface.positions(scaled)[:, :2] - origin[:2] - 0.5 * (square[:4] - 0.5)).max() < 1e-9


def test_curves_stay_curves_on_a_plane():
    surface = plane()
    anchor = surface.closest_points(np.array([[0.5, 0.5, 0.0]]))[0][0]
    placement = Placement(rotation=along_x(surface, anchor))
    (points, _), = map_drawing(surface, anchor, parse_path("M 0.5 0 A 0.5 0.5 0 0 1 0 0.5"), placement, samples=9)
    radii = np.linalg.norm(surface.positions(points)[:, :2] - surface.positions(anchor)[:2], axis=1)
    assert np.abs(radii - 0.5).max() < 0.5 * 3e-4                   # the arc's cubic, not its chord
    assert radii.min() > 0.49


def test_straight_strokes_from_the_anchor_keep_their_length_on_a_sphere():
    sphere = MeshSurface(*icosphere(4))
    anchor = sphere.closest_points(np.array([[0.3, 0.2, 0.93]]))[0][0]
    rng = np.random.default_rng(12)
    angles = rng.uniform(0, 2 * np.pi, 8)
    lengths = rng.uniform(0.1, 0.6, 8)
    ends = np.stack([lengths * np.cos(angles), lengths * np.sin(angles)], axis=1)
    mapped = map_points(sphere, anchor, ends)
    found = sphere.dist(np.broadcast_to(anchor, (8, 4)), mapped)
    assert np.abs(found - lengths).max() < 1e-9


def test_bad_placements_are_errors():
    surface = plane()
    anchor = surface.closest_points(np.array([[0.5, 0.5, 0.0]]))[0][0]
    with pytest.raises(ManifoldError, match="scale"):
        map_points(surface, anchor, [[1, 0]], Placement(scale=0.0))
    with pytest.raises(ManifoldError, match="samples"):
        map_drawing(surface, anchor, parse_path("M 0 0 L 1 0"), samples=1)


def test_angle_of_a_direction_turns_the_drawing_onto_it():
    surface = plane()
    anchor = surface.closest_points(np.array([[0.4, 0.3, 0.0]]))[0][0]
    direction = np.array([np.cos(0.7), np.sin(0.7), 0.3])
    rotation = angle_of(surface, anchor, direction)
    end = surface.positions(map_points(surface, anchor, [[1.0, 0.0]], Placement(rotation=rotation)))[0]
    assert np.allclose(end - surface.positions(anchor), [np.cos(0.7), np.sin(0.7), 0.0], atol=1e-9)
    with pytest.raises(ManifoldError, match="normal"):
        angle_of(surface, anchor, [0, 0, 1])
