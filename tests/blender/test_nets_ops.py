"""A Chebyshev net on S² and its K-surface as meshes (issue 22 §3, Fig. 9), checked from the
meshes' own vertices: the Chebyshev condition (equal opposite edges in every quad), Pinkall's
vertex stars (planar, orthogonal to the net's point there), and the engine's net and surface."""

import bpy
import numpy as np
import pytest

import manifolds as mf
from manifolds import nets
from scene_helpers import add_empties

#: Mesh coordinates are float32 (about 6e-8 relative).
FLOAT32 = 1e-6


def grid(obj, size):
    mesh = obj.data
    flat = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", flat)
    return flat.reshape(size, size, 3)


def made(resolution, **options):
    assert bpy.ops.mbezier.add_chebyshev_net(resolution=resolution, **options) == {'FINISHED'}
    net, surface = (bpy.data.objects[name] for name in ("Chebyshev Net", "K-Surface"))
    assert len(net.data.polygons) == len(surface.data.polygons) == resolution ** 2
    return grid(net, resolution + 1), grid(surface, resolution + 1)


@pytest.mark.parametrize("resolution", (4, 24))
def test_the_net_is_chebyshev_and_the_surface_pinkalls(scene, resolution):
    net, surface = made(resolution, radius=2.0, scale=0.5)
    unit = net / 2.0
    assert np.abs(np.linalg.norm(unit, axis=-1) - 1).max() < FLOAT32
    angle = mf.Sphere(2).dist
    down = angle(unit[:-1], unit[1:])                 # (res, res+1) edges
    across = angle(unit[:, :-1], unit[:, 1:])
    assert np.abs(down[:, :-1] - down[:, 1:]).max() < 10 * FLOAT32        # opposite edges of each quad
    assert np.abs(across[:-1] - across[1:]).max() < 10 * FLOAT32
    assert down.min() > 1e-3                                              # not a degenerate grid
    # every edge at f_ij is orthogonal to N_ij, so the vertex star is planar with normal N_ij
    edges = [surface[1:] - surface[:-1], surface[:-1] - surface[1:], surface[:, 1:] - surface[:, :-1],
             surface[:, :-1] - surface[:, 1:]]
    normals = [unit[:-1], unit[1:], unit[:, :-1], unit[:, 1:]]
    for edge, normal in zip(edges, normals):
        assert np.abs(np.sum(edge * normal, axis=-1)).max() < 10 * FLOAT32 * np.abs(edge).max()
    row, column = (mf.Sphere(2).from_directions(directions) for directions in _defaults())
    engine = nets.bezier_chebyshev_net(row, column, resolution)
    assert np.abs(unit - engine).max() < FLOAT32
    assert np.abs(surface - 0.5 * nets.k_surface(engine)).max() < FLOAT32


def _defaults():
    from bl_ext.user_default.manifold_bezier.operators import nets as net_ops
    return np.array(net_ops.DEFAULT_ROW), np.array(net_ops.DEFAULT_COLUMN)


def test_a_net_from_seven_empties_and_its_errors(scene, undo):
    points = [(0, 0, 2), (1, 0.2, 2), (2, -0.3, 1), (2, 0.2, 0), (0.2, 1, 2), (-0.3, 2, 1), (0.2, 2, 0)]
    add_empties(points, names=[f"P{i}" for i in range(7)])
    net, _ = made(6, use_empties=True)
    s2 = mf.Sphere(2)
    t = np.linspace(0, 1, 7)
    assert np.abs(net[:, 0] - mf.bezier(s2.geodesic, s2.from_directions(points[:4]), t)).max() < FLOAT32
    assert np.abs(net[0] - mf.bezier(s2.geodesic, s2.from_directions(points[:1] + points[4:]), t)).max() < FLOAT32
    for i in range(6):                                   # the new meshes took the selection
        bpy.data.objects[f"P{i}"].select_set(True)
    before = set(bpy.data.objects)
    with pytest.raises(RuntimeError, match="select seven empties .* got 6"):
        bpy.ops.mbezier.add_chebyshev_net(use_empties=True)
    assert set(bpy.data.objects) == before


def test_undo_removes_both_meshes(scene, undo):
    assert bpy.ops.mbezier.add_chebyshev_net('EXEC_DEFAULT', True, resolution=3) == {'FINISHED'}
    with undo():
        bpy.ops.ed.undo()
        assert "K-Surface" not in bpy.data.objects and "Chebyshev Net" not in bpy.data.objects
        bpy.ops.ed.redo()
    assert len(bpy.data.objects["K-Surface"].data.polygons) == 9
