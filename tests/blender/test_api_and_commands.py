"""The Python API (api.py) and the `curve` and `rebuild` subcommands of the command line: curves
from vertex indices or world positions with the operators' own checks, mesh files read in their
own coordinates, polylines written as .obj/.csv/.npy, and a file rebuilt after its mesh changed
upstream matching a fresh build."""

import importlib
from contextlib import contextmanager

import numpy as np
import pytest

import bpy
import sandbox


@pytest.fixture
def api(addon):
    return importlib.import_module(sandbox.MODULE + ".api")


@pytest.fixture
def cli(addon):
    return importlib.import_module(sandbox.MODULE + ".cli")


@pytest.fixture
def manifold_error(addon):
    return importlib.import_module(sandbox.MODULE + ".manifolds").ManifoldError


def _sphere(name="Ball", location=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=3, radius=1.0, location=location)
    obj = bpy.context.active_object
    obj.name = name
    obj.scale = scale
    bpy.context.view_layer.update()
    return obj


def _world_vertices(obj, indices):
    matrix = np.array(obj.matrix_world)
    local = np.array([obj.data.vertices[i].co[:] for i in indices])
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def test_curve_from_vertex_indices_runs_through_them_in_world_space(api, scene):
    ball = _sphere(location=(2.0, -1.0, 0.5), scale=(1.5, 0.7, 2.0))
    curve = api.curve_on_mesh(ball, [0, 17, 40, 101], samples=33, offset=0.0)
    points = api.world_points(curve)
    assert curve.manifold_bezier.kind == 'MESH' and curve.manifold_bezier.mesh == ball
    assert len(points) == 33
    ends = _world_vertices(ball, [0, 101])
    # float32 curve points; the object's scale is up to 2
    np.testing.assert_allclose(points[[0, -1]], ends, atol=1e-5)


def test_curve_from_world_positions_binds_to_nearest_surface_points(api, scene):
    from mathutils.bvhtree import BVHTree
    ball = _sphere(location=(0.0, 0.0, 3.0))
    targets = np.array([[1.3, 0.0, 3.0], [0.0, 1.4, 3.2], [-1.2, 0.2, 3.5]])
    curve = api.curve_on_mesh(ball, targets, geodesic='STRAIGHTEST', evaluation='INTERPOLATE', offset=0.0)
    points = api.world_points(curve)
    # an interpolating curve passes its control points: the surface points nearest the targets
    tree = BVHTree.FromObject(ball, bpy.context.evaluated_depsgraph_get())
    nearest = np.array([tree.find_nearest(target - (0.0, 0.0, 3.0))[0][:] for target in targets]) + (0, 0, 3.0)
    np.testing.assert_allclose(points[[0, -1]], nearest[[0, -1]], atol=1e-5)


@pytest.mark.parametrize("controls, options, message", [
    ([3], {}, "at least two control points"),
    ([3, 100000], {}, "vertex 100000 is not a vertex of 'Ball'"),
    ([3, -1], {}, "vertex indices count from 0"),
    ([[0.0, 0.0]] * 2, {}, "shape (2, 2)"),
    ([3, 5], {"geodesic": 'GREAT_CIRCLE'}, "geodesic: expected one of SHORTEST"),
    ([3, 5], {"colour": 'RED'}, "unknown options colour"),
    ([3, 5, 9], {"geodesic": 'TANGENT_PROJECTION', "evaluation": 'INTERPOLATE'}, "Interpolate needs a geodesic"),
])
def test_bad_input_gets_the_operators_message(api, scene, manifold_error, controls, options, message):
    ball = _sphere()
    before = set(bpy.data.objects)
    with pytest.raises(manifold_error, match=None) as caught:
        api.curve_on_mesh(ball, controls, **options)
    assert message in str(caught.value)
    assert set(bpy.data.objects) == before                      # nothing half-made


def test_api_curve_is_one_undo_step(api, scene, undo):
    ball = _sphere()
    bpy.ops.ed.undo_push(message="sphere")
    api.curve_on_mesh(ball, [0, 40])
    assert sum(obj.type == 'CURVE' for obj in bpy.data.objects) == 1
    with undo():
        bpy.ops.ed.undo()
    assert sum(obj.type == 'CURVE' for obj in bpy.data.objects) == 0
    assert "Ball" in bpy.data.objects


def test_surface_from_empties_in_name_order(api, scene, manifold_error):
    from scene_helpers import add_empties
    empties = add_empties([(0, 0, 0), (1, 0, 1), (2, 1, 0)], names=["A", "B", "C"])
    tube = api.surface('CANAL', controls=empties, radius=0.2, samples=16, sides=8)
    assert tube.type == 'MESH' and tube.manifold_bezier_surface.kind == 'CANAL'
    assert [c.source for c in tube.manifold_bezier_surface.controls] == empties
    with pytest.raises(manifold_error, match="order of their names"):
        api.surface('CANAL', controls=empties[::-1])
    with pytest.raises(manifold_error, match="kind: expected one of CANAL"):
        api.surface('TUBE', controls=empties)


def _write_obj(path, vertices, faces):
    with open(path, "w") as out:
        out.writelines(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices.tolist())
        out.writelines("f " + " ".join(str(i + 1) for i in face) + "\n" for face in faces)


def _write_ply(path, vertices, faces):
    with open(path, "w") as out:
        out.write(f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty float x\nproperty float y\n"
                  f"property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
        out.writelines(f"{x!r} {y!r} {z!r}\n" for x, y, z in vertices.tolist())
        out.writelines(f"{len(face)} " + " ".join(map(str, face)) + "\n" for face in faces)


def _write_stl(path, vertices, faces):
    """ASCII STL: corners by position only (Blender merges them back into shared vertices)."""
    with open(path, "w") as out:
        out.write("solid ball\n")
        for face in faces:
            out.write(" facet normal 0 0 0\n  outer loop\n")
            out.writelines(f"   vertex {x!r} {y!r} {z!r}\n" for x, y, z in vertices[list(face)].tolist())
            out.write("  endloop\n endfacet\n")
        out.write("endsolid ball\n")


def _mesh_arrays():
    """A bumpy sphere off the origin, Z up, as plain arrays (the file's own coordinates)."""
    ball = _sphere()
    vertices = np.array([v.co[:] for v in ball.data.vertices]) * (1.0, 0.8, 1.3) + (0.5, 2.0, -1.0)
    faces = [tuple(p.vertices) for p in ball.data.polygons]
    bpy.data.objects.remove(ball)
    return vertices, faces


@pytest.mark.parametrize("suffix, writer", [(".obj", _write_obj), (".ply", _write_ply)])
def test_curve_command_reads_the_file_in_its_own_coordinates(cli, scene, tmp_path, suffix, writer, capsys):
    vertices, faces = _mesh_arrays()
    mesh_file = tmp_path / f"ball{suffix}"
    writer(mesh_file, vertices, faces)
    outputs = [tmp_path / name for name in ("curve.npy", "curve.csv", "curve.obj", "curve.blend")]
    status = cli.main(["curve", str(mesh_file), "--controls", "0", "17", "40", "101", "--samples", "21",
                       "--out", *map(str, outputs)])
    assert status == 0, capsys.readouterr().err
    points = np.load(outputs[0])
    assert points.shape == (21, 3)
    np.testing.assert_allclose(points[[0, -1]], vertices[[0, 101]], atol=1e-5)     # no axis conversion
    np.testing.assert_allclose(np.loadtxt(outputs[1], delimiter=",", skiprows=1), points, atol=1e-12)
    obj_lines = outputs[2].read_text().splitlines()
    assert sum(line.startswith("v ") for line in obj_lines) == 21
    assert obj_lines[-1] == "l " + " ".join(str(i) for i in range(1, 22))
    bpy.ops.wm.open_mainfile(filepath=str(outputs[3]))
    curves = [obj for obj in bpy.data.objects if obj.type == 'CURVE']
    assert len(curves) == 1 and curves[0].manifold_bezier.mesh.name == "ball"


@pytest.mark.parametrize("suffix, writer", [(".obj", _write_obj), (".stl", _write_stl)])
def test_curve_command_takes_positions_including_negative_ones(cli, scene, tmp_path, suffix, writer, capsys):
    vertices, faces = _mesh_arrays()
    writer(tmp_path / f"ball{suffix}", vertices, faces)
    start, end = vertices[5], vertices[60]
    assert start.min() < 0 and end.min() < 0
    status = cli.main(["curve", str(tmp_path / f"ball{suffix}"), "--controls", ",".join(map(repr, start.tolist())),
                       ",".join(map(repr, end.tolist())), "--geodesic", "locally-shortest", "--samples", "9",
                       "--out", str(tmp_path / "c.npy")])
    assert status == 0, capsys.readouterr().err
    np.testing.assert_allclose(np.load(tmp_path / "c.npy")[[0, -1]], [start, end], atol=1e-5)


@pytest.mark.parametrize("argv, message", [
    (["curve", "missing.obj", "--controls", "1", "2", "--out", "c.npy"], "no such file"),
    (["curve", "mesh.txt", "--controls", "1", "2", "--out", "c.npy"], "expected a .obj / .ply / .stl / .blend"),
    (["curve", "{obj}", "--controls", "1", "x", "--out", "c.npy"], "cannot read 'x'"),
    (["curve", "{obj}", "--controls", "1,2", "3", "--out", "c.npy"], "three coordinates"),
    (["curve", "{obj}", "--controls", "1", "2", "--out", "c.txt"], "write a .blend, .obj, .csv or .npy"),
    (["curve", "{obj}", "--controls", "1", "2", "--geodesic", "great-circle", "--out", "c.npy"], "invalid choice"),
    (["rebuild", "scene.obj"], "expected a .blend file"),
])
def test_bad_command_arguments_exit_2(cli, scene, tmp_path, argv, message, capsys):
    (tmp_path / "ball.obj").write_text("v 0 0 0\n")
    argv = [a.format(obj=tmp_path / "ball.obj") for a in argv]
    assert cli.main(argv) == 2
    assert message in capsys.readouterr().err


def test_curve_command_failure_exits_1_with_the_reason(cli, scene, tmp_path, capsys):
    vertices, faces = _mesh_arrays()
    _write_obj(tmp_path / "ball.obj", vertices, faces)
    assert cli.main(["curve", str(tmp_path / "ball.obj"), "--controls", "0", "99999", "--out",
                     str(tmp_path / "c.npy")]) == 1
    assert "vertex 99999 is not a vertex of 'ball'" in capsys.readouterr().err
    assert not (tmp_path / "c.npy").exists()


@contextmanager
def _extension_not_listening(live=None):
    """Change a file as another tool would, with the extension's live updates not running."""
    operators = importlib.import_module(sandbox.MODULE + ".operators")
    handlers = bpy.app.handlers.depsgraph_update_post
    for handler in operators.HANDLERS:
        handlers.remove(handler)
    try:
        yield
    finally:
        handlers.extend(operators.HANDLERS)


def test_rebuild_brings_a_file_up_to_date_with_its_changed_mesh(api, cli, scene, tmp_path, capsys):
    live = importlib.import_module(sandbox.MODULE + ".operators.live")
    ball = _sphere()
    api.curve_on_mesh(ball, [0, 17, 40, 101], samples=40, offset=0.0)
    path = tmp_path / "scene.blend"
    with _extension_not_listening(live):
        co = np.empty(3 * len(ball.data.vertices))
        ball.data.vertices.foreach_get("co", co)
        ball.data.vertices.foreach_set("co", co * np.tile((1.0, 1.0, 1.6), len(co) // 3))
        ball.data.update()
        bpy.ops.wm.save_as_mainfile(filepath=str(path))
    capsys.readouterr()
    assert cli.main(["rebuild", str(path), "--save"]) == 0
    out = capsys.readouterr().out
    assert "Ball Curve (curve on Ball): changed, moved up to" in out
    assert "1 live object: 1 changed, 0 unchanged, 0 failed" in out

    bpy.ops.wm.open_mainfile(filepath=str(path))
    rebuilt = bpy.data.objects["Ball Curve"]
    fresh = api.curve_on_mesh(bpy.data.objects["Ball"], [0, 17, 40, 101], samples=40, offset=0.0)
    np.testing.assert_allclose(api.world_points(rebuilt), api.world_points(fresh), atol=1e-6)
    capsys.readouterr()
    assert cli.main(["rebuild", str(path)]) == 0                 # now up to date
    assert "1 live object: 0 changed, 1 unchanged, 0 failed" in capsys.readouterr().out


def test_rebuild_reports_failures_and_exits_1(api, cli, scene, tmp_path, capsys):
    ball = _sphere()
    api.curve_on_mesh(ball, [0, 40])
    bpy.data.objects.remove(ball)
    path = tmp_path / "orphan.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    capsys.readouterr()
    assert cli.main(["rebuild", str(path)]) == 1
    captured = capsys.readouterr()
    assert "1 failed" in captured.out
    assert "failed: the" in captured.err and "gone" in captured.err


def test_help_lists_the_three_subcommands(cli, capsys):
    assert cli.main(["--help"]) == 0
    text = capsys.readouterr().out
    for subcommand in ("figures", "rebuild", "curve"):
        assert f"    {subcommand} " in text
    assert cli.main(["curve", "--help"]) == 0
    assert "--controls C [C ...]" in capsys.readouterr().out


def test_api_curve_on_a_metaball_from_positions(api, scene, manifold_error):
    bpy.ops.object.metaball_add(type='BALL', radius=1.0, location=(0.0, 0.0, 0.0))
    ball = bpy.context.active_object
    curve = api.curve_on_mesh(ball, [(1.5, 0.0, 0.0), (0.0, 1.5, 0.3), (-1.4, 0.2, 0.0)], geodesic='PROJECTION',
                              samples=17, offset=0.0)
    assert curve.manifold_bezier.mesh == ball and len(api.world_points(curve)) == 17
    with pytest.raises(manifold_error, match="no vertices to pick"):
        api.curve_on_mesh(ball, [0, 1])


def test_rebuild_covers_tensor_curves_and_baked_motions(cli, scene, tmp_path, capsys):
    """Every live kind follows its inputs on rebuild: a tensor curve's control ellipsoid and a
    motion's key-pose object moved while the extension was not running."""
    ellipsoids = []
    for i in range(3):
        empty = bpy.data.objects.new(f"E.{i}", None)
        bpy.context.collection.objects.link(empty)
        empty.location, empty.scale = (2.0 * i, 0.0, 0.0), (1.0, 0.5 + 0.2 * i, 0.4)
        empty.select_set(True)
        ellipsoids.append(empty)
    bpy.context.view_layer.update()
    assert bpy.ops.mbezier.add_tensor_curve(count=5) == {'FINISHED'}
    for obj in bpy.context.selected_objects:
        obj.select_set(False)
    keys = []
    for i in range(3):
        empty = bpy.data.objects.new(f"K.{i}", None)
        bpy.context.collection.objects.link(empty)
        empty.location, empty.rotation_euler = (0.0, i, 0.5 * i), (0.0, 0.0, 0.4 * i)
        empty.select_set(True)
        keys.append(empty)
    bpy.ops.mesh.primitive_cube_add(size=0.3)
    for empty in keys:
        empty.select_set(True)
    bpy.context.view_layer.update()
    assert bpy.ops.mbezier.bake_motion() == {'FINISHED'}
    path = tmp_path / "live.blend"
    with _extension_not_listening():
        ellipsoids[2].location.z = 1.0
        keys[1].location.x = 0.7
        bpy.context.view_layer.update()
        bpy.ops.wm.save_as_mainfile(filepath=str(path))
    capsys.readouterr()
    assert cli.main(["rebuild", str(path)]) == 0
    out = capsys.readouterr().out
    assert "(tensor curve): changed, moved up to" in out and "(rigid motion): changed, moved up to" in out
    assert "2 live objects: 2 changed, 0 unchanged, 0 failed" in out
