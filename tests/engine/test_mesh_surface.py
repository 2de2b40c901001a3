"""Mesh ingestion, validation, surface points and closest points (manifolds.mesh)."""

import numpy as np
import pytest

import manifolds as mf
from manifolds.mesh import MeshSurface
from meshes import bumpy_patch, icosphere, torus


def raises(pattern):
    return pytest.raises(mf.ManifoldError, match=pattern)


def cube():
    vertices = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return vertices, np.array(quads)


def test_quads_and_ngons_are_triangulated_and_mapped_back():
    vertices, quads = torus(8, 6)
    mesh = MeshSurface(vertices, quads)
    assert len(mesh.triangles) == 2 * len(quads)
    assert np.array_equal(np.bincount(mesh.triangle_face), np.full(len(quads), 2))
    hexagon = np.array([[np.cos(a), np.sin(a), 0.0] for a in np.linspace(0, 2 * np.pi, 7)[:-1]] + [[0, 0, 1.0]])
    faces = [list(range(6))[::-1]] + [[i, (i + 1) % 6, 6] for i in range(6)]
    ngon = MeshSurface(hexagon, faces)
    assert len(ngon.triangles) == 4 + 6 and np.array_equal(np.bincount(ngon.triangle_face)[:1], [4])
    assert ngon.area[ngon.triangle_face == 0].sum() == pytest.approx(3 * np.sqrt(3) / 2)


def test_geometry_of_a_closed_mesh_obeys_gauss_bonnet():
    """Σ (2π − Θ(v)) = 2π χ: 4π on a sphere, 0 on a torus (the angle sums are right)."""
    for (vertices, faces), euler in ((icosphere(2), 2), (torus(), 0)):
        mesh = MeshSurface(vertices, faces)
        assert np.sum(2 * np.pi - mesh.angle_sum) == pytest.approx(2 * np.pi * euler, abs=1e-9)
        assert not mesh.topology.is_boundary_vertex.any()
    patch = MeshSurface(*bumpy_patch())
    assert patch.topology.is_boundary_vertex.sum() == 4 * 16


def test_duplicated_vertices_are_welded():
    """A cube whose faces each have their own four vertices (like a UV-split mesh) is one closed
    surface after welding."""
    vertices, quads = cube()
    split = vertices[quads.reshape(-1)]
    faces = np.arange(24).reshape(6, 4)
    mesh = MeshSurface(split, faces)
    assert len(mesh.vertices) == 8
    assert not mesh.topology.is_boundary_vertex.any()
    assert len(np.unique(mesh.component)) == 1


def test_welding_keeps_the_input_order_of_vertices():
    """Welded vertices are numbered by their first input vertex (so a sculpt that moves vertices
    keeps the numbering), −0.0 and 0.0 are one position, and distinct vertices map to themselves."""
    from manifolds.mesh.topology import weld_vertices
    vertices = np.array([[1.0, 0, 0], [0, -0.0, 0], [0.5, 2, 0], [0, 0.0, 0], [1, 0, 0], [-3, 1, 1]])
    welded, welded_of, first = weld_vertices(vertices)
    assert welded_of.tolist() == [0, 1, 2, 1, 0, 3] and first.tolist() == [0, 1, 2, 5]
    assert np.array_equal(welded, vertices[first])
    moved = np.random.default_rng(4).normal(size=(50, 3))
    _, identity, _ = weld_vertices(moved)
    assert np.array_equal(identity, np.arange(50))


def test_the_packed_sort_orders_as_a_stable_argsort():
    """Sorting keys packed with their index (what the half-edge pairing and the vertex fans use)
    gives the order and sorted keys of a stable argsort, ties in index order; keys too large to
    pack take the argsort itself."""
    from manifolds.mesh.topology import stable_sort
    keys = np.random.default_rng(8).integers(0, 40, size=500)
    expected = np.argsort(keys, kind="stable")
    for bound in (40, 2 ** 62):                    # packed, and too large to pack with 500 indices
        order, ordered = stable_sort(keys, bound)
        assert np.array_equal(order, expected) and np.array_equal(ordered, keys[expected])


def test_collapsed_faces_are_dropped_and_reported():
    vertices, quads = cube()
    faces = quads.tolist() + [[0, 0, 1]]
    mesh = MeshSurface(vertices, faces)
    assert mesh.dropped_faces.tolist() == [6] and len(mesh.triangles) == 12


def test_zero_area_and_sliver_faces_are_accepted():
    """A face with collinear corners (zero area) and a sliver keep finite angles; the flat one
    has no normal."""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 1, 0], [1, -1e-7, 0]], dtype=float)
    mesh = MeshSurface(vertices, [[0, 1, 3], [1, 2, 3], [0, 2, 1], [0, 4, 2]])
    assert np.all(np.isfinite(mesh.corner_angle))
    assert mesh.area[2] == 0 and np.all(mesh.normal[2] == 0)
    assert sorted(mesh.corner_angle[2].tolist()) == pytest.approx([0, 0, np.pi])
    assert 0 < mesh.area[3] < 1e-6 and np.linalg.norm(mesh.normal[3]) == pytest.approx(1)


def test_several_components_are_labelled():
    vertices, quads = cube()
    both = MeshSurface(np.concatenate([vertices, vertices + 3]), np.concatenate([quads, quads + 8]))
    assert len(np.unique(both.component)) == 2
    points = both.at_vertices(np.array([0, 9]))
    with raises(r"control points\[1\]: lies on a different connected component"):
        both.same_component(points)


def test_non_manifold_edge_is_named():
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], dtype=float)
    with raises(r"non-manifold edge between vertices 0 and 1, shared by 3 faces \[0, 1, 2\]"):
        MeshSurface(vertices, [[0, 1, 2], [1, 0, 3], [0, 1, 4]])


def test_non_manifold_vertex_is_named():
    """Two triangles touching at one vertex only (a bow tie)."""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], dtype=float)
    with raises(r"non-manifold vertex 0: its faces \[0, 1\] form 2 separate fans"):
        MeshSurface(vertices, [[0, 1, 2], [0, 3, 4]])


def test_inconsistent_winding_is_named():
    vertices, quads = cube()
    quads = quads.copy()
    quads[1] = quads[1][::-1]
    with raises(r"faces \d and \d are wound in opposite directions .*Recalculate"):
        MeshSurface(vertices, quads)


def test_bad_indices_and_positions():
    vertices, quads = cube()
    with raises(r"faces\[2\]: vertex index out of range 0..7"):
        MeshSurface(vertices, np.where(np.arange(24).reshape(6, 4) == 9, 8, quads))
    bad = vertices.copy()
    bad[3, 1] = np.nan
    with raises(r"vertices: contains NaN or inf"):
        MeshSurface(bad, quads)
    with raises(r"faces\[0\]: a face needs at least 3 vertices"):
        MeshSurface(vertices, [[0, 1]])


def test_surface_points_round_trip_and_validate():
    mesh = MeshSurface(*icosphere(2))
    rng = np.random.default_rng(5)
    bary = rng.dirichlet([1, 1, 1], size=20)
    points = mesh.surface_points(rng.integers(0, len(mesh.triangles), 20), bary)
    positions = mesh.positions(points)
    found, distance = mesh.closest_points(positions)
    assert distance.max() < 1e-12
    assert np.abs(mesh.positions(found) - positions).max() < 1e-12
    with raises(r"control points\[0\]: must satisfy barycentric coordinates sum to 1"):
        mesh.check(np.array([[0, 0.5, 0.5, 0.5]]), "control points")
    with raises(r"must satisfy triangle index an integer"):
        mesh.check(np.array([[1e9, 1, 0, 0]]), "control points")


def test_closest_points_match_brute_force(rng=np.random.default_rng(8)):
    """Against the minimum over every triangle, for points near and far from the surface: a few
    queries by bounding spheres (no grid yet), then many at once through the grid."""
    from manifolds.mesh.locate import closest_on_triangles
    mesh = MeshSurface(*bumpy_patch())
    corners = mesh.vertices[mesh.triangles]
    heights = np.array([[1, 1, scale] for scale in (0.05, 0.5, 3.0)])[:, None]
    queries = (rng.uniform(-1.2, 1.2, size=(3, 15, 3)) * heights).reshape(-1, 3)
    brute = [np.sqrt(closest_on_triangles(q, corners[:, 0], corners[:, 1], corners[:, 2])[1].min()) for q in queries]
    few = np.concatenate([mesh.closest_points(q[None])[1] for q in queries])
    assert "grid" not in mesh.__dict__
    _, many = mesh.closest_points(queries)
    assert "grid" in mesh.__dict__ and len(queries) > mesh.FEW_QUERIES
    assert np.abs(few - brute).max() < 1e-12 and np.abs(many - brute).max() < 1e-12


def test_control_points_from_vertices_positions_or_surface_points():
    vertices, faces = icosphere(1)
    mesh = MeshSurface(vertices, faces)
    at_vertices = mesh.to_surface_points(np.array([0, 5, 7]))
    assert np.abs(mesh.positions(at_vertices) - vertices[[0, 5, 7]]).max() < 1e-15
    near = mesh.to_surface_points(vertices[[0, 5]] * 1.001)
    assert np.abs(mesh.positions(near) - vertices[[0, 5]]).max() < 0.01
    with raises(r"control points\[0\]: farther than 0.0001 from the surface"):
        mesh.to_surface_points(vertices[[0, 5]] * 1.5, max_distance=1e-4)
    assert np.array_equal(mesh.to_surface_points(at_vertices), at_vertices)
    with raises(r"control points\[1\]: vertex index out of range 0..41 \(got 100\)"):
        mesh.to_surface_points(np.array([0, 100]))
    with raises(r"expected vertex indices \(k,\), surface points \(k, 4\) or positions \(k, 3\)"):
        mesh.to_surface_points(np.zeros((2, 5)))
