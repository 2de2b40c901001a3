"""The command line (cli.py) and the paper's figures (figures/): the subcommands' help and errors,
a small render that writes a non-empty PNG and a .blend holding the figure's live objects."""

import importlib

import numpy as np
import pytest

import bpy
import sandbox


@pytest.fixture
def cli(addon):
    return importlib.import_module(sandbox.MODULE + ".cli")


@pytest.fixture
def figures(addon):
    return importlib.import_module(sandbox.MODULE + ".figures")


def test_help_lists_subcommands_and_every_figure(cli, figures, capsys):
    assert cli.main(["--help"]) == 0
    assert "figures" in capsys.readouterr().out
    assert cli.main(["figures", "--help"]) == 0
    text = capsys.readouterr().out
    for figure in figures.FIGURES:
        line = next(line for line in text.splitlines() if line.strip().startswith(f"{figure.number}  "))
        assert figure.caption in line
        assert ("not yet available" in line) == (figure.build is None)


@pytest.mark.parametrize("argv, message", [
    (["figures", "--only", "12"], "the paper has no figure 12"),
    (["figures", "--only", "3,x"], "cannot read 'x'"),
    (["figures", "--only", "6-4"], "a range runs from low to high"),
    (["figures", "--resolution", "0", "10"], "must be at least 1"),
    (["figures", "--engine", "eevee"], "invalid choice: 'eevee'"),
    (["render"], "invalid choice: 'render'"),
    ([], "required: <subcommand>"),
])
def test_bad_arguments_exit_2_with_argparse_message(cli, argv, message, capsys):
    assert cli.main(argv) == 2
    assert message in capsys.readouterr().err


def _image(path, size):
    image = bpy.data.images.load(str(path))
    try:
        assert tuple(image.size) == size
        pixels = np.empty(size[0] * size[1] * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(-1, 4)[:, :3]
    finally:
        bpy.data.images.remove(image)


def test_figures_render_png_and_blend_with_progress(cli, figures, tmp_path, capsys):
    status = cli.main(["figures", "--only", "2,3,9", "--out", str(tmp_path), "--resolution", "96", "64",
                       "--samples", "1"])
    out = capsys.readouterr().out
    assert status == 0
    assert "figure 2 (1 of 3)" in out and "figure 3 (2 of 3)" in out and "figure 9 (3 of 3)" in out
    assert "3 rendered, 0 not yet available, 0 failed" in out
    for number in (2, 3, 9):
        rgb = _image(tmp_path / f"figure_{number}.png", (96, 64))
        assert rgb.std() > 0.05                                    # not a blank frame
        assert (tmp_path / f"figure_{number}.blend").stat().st_size > 0


def test_a_figure_not_yet_available_is_said_and_skipped(cli, figures, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(figures, "FIGURES", tuple(f if f.number != 7 else type(f)(7, f.caption, missing="not yet")
                                                   for f in figures.FIGURES))
    monkeypatch.setattr(figures, "BY_NUMBER", {f.number: f for f in figures.FIGURES})
    assert cli.main(["figures", "--only", "7", "--out", str(tmp_path), "--resolution", "32", "32"]) == 0
    out = capsys.readouterr().out
    assert "figure 7 (1 of 1)" in out and "skipped, not yet" in out
    assert "0 rendered, 1 not yet available, 0 failed" in out
    assert not (tmp_path / "figure_7.png").exists()


def test_figure_2_is_a_live_motion_through_its_key_poses(cli, tmp_path):
    """Fig. 2's .blend: the body's baked motion (the closest-point projection of the Bézier curve of
    four key poses) with its trail of refined poses, still following the key-pose objects."""
    assert cli.main(["figures", "--only", "2", "--out", str(tmp_path), "--resolution", "32", "32",
                     "--samples", "1"]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "figure_2.blend"))
    settings = bpy.data.objects["Rigid body"].manifold_bezier_motion
    assert (settings.kind, settings.geometry, settings.evaluation) == ('MOTION', 'PROJECTION', 'BEZIER')
    assert [c.source.name for c in settings.controls] == [f"Key pose {i}" for i in range(4)]
    trail = sorted(settings.trail.objects, key=lambda o: o.name)
    assert len(trail) == 9
    for end, key in ((trail[0], "Key pose 0"), (trail[-1], "Key pose 3")):   # a Bézier motion's ends
        pose = np.array(bpy.data.objects[key].matrix_world)
        pose[:3, :3] /= np.linalg.norm(pose[:3, :3], axis=0)
        assert np.abs(np.array(end.matrix_world) - pose).max() < 1e-5
    rotations = np.array([np.array(member.matrix_world)[:3, :3] for member in trail])
    assert np.abs(np.swapaxes(rotations, 1, 2) @ rotations - np.eye(3)).max() < 1e-5


def test_figure_9_is_a_chebyshev_net_and_its_k_surface(cli, tmp_path):
    assert cli.main(["figures", "--only", "9", "--out", str(tmp_path), "--resolution", "32", "32",
                     "--samples", "1"]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "figure_9.blend"))
    mesh = bpy.data.objects["Chebyshev Net"].data
    flat = np.empty(3 * len(mesh.vertices))
    mesh.vertices.foreach_get("co", flat)
    size = int(round(np.sqrt(len(mesh.vertices))))
    net = flat.reshape(size, size, 3)
    angle = np.arccos(np.clip(np.sum(net[1:] * net[:-1], axis=-1), -1, 1))
    assert size == 25 and np.abs(angle[:, 1:] - angle[:, :-1]).max() < 1e-5   # equal opposite edges
    assert len(bpy.data.objects["K-Surface"].data.polygons) == 24 * 24


def test_saved_figure_holds_the_live_tools_objects(cli, tmp_path):
    """Fig. 6's .blend opens with its curve still a live curve on the polyhedron: four control
    points bound to the mesh, and its control polygon of degree-one segments."""
    assert cli.main(["figures", "--only", "6", "--out", str(tmp_path), "--resolution", "48", "32",
                     "--samples", "1"]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "figure_6.blend"))
    curves = [obj for obj in bpy.data.objects if obj.type == 'CURVE' and obj.manifold_bezier.controls]
    assert len(curves) == 2
    for curve in curves:
        assert curve.manifold_bezier.mesh.name == "Polyhedron"
        assert len(curve.manifold_bezier.controls) == 4
    assert sorted(curve.manifold_bezier.layout for curve in curves) == ['C0', 'SINGLE']


def test_figure_1_draws_the_analytic_torus_curve(cli, tmp_path):
    """Fig. 1's curve and polygon are live curves on the exact torus (an analytic empty), lifted
    off it by their Normal Offset exactly."""
    assert cli.main(["figures", "--only", "1", "--out", str(tmp_path), "--resolution", "48", "32",
                     "--samples", "1"]) == 0
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "figure_1.blend"))
    curves = [obj for obj in bpy.data.objects if obj.type == 'CURVE' and obj.manifold_bezier.controls]
    assert len(curves) == 2
    target = curves[0].manifold_bezier.mesh
    assert target.type == 'EMPTY' and target.manifold_bezier_analytic.shape == 'TORUS'
    shape = target.manifold_bezier_analytic
    for curve in curves:
        assert curve.manifold_bezier.mesh == target and curve.manifold_bezier.status == ""
        spline = curve.data.splines[0]
        points = np.empty(4 * len(spline.points))
        spline.points.foreach_get("co", points)
        matrix = np.array(curve.matrix_world)
        world = points.reshape(-1, 4)[:, :3] @ matrix[:3, :3].T + matrix[:3, 3]
        tube = np.hypot(np.hypot(world[:, 0], world[:, 1]) - shape.major_radius, world[:, 2])
        offset = curve.manifold_bezier.offset
        assert np.abs(tube - shape.minor_radius - offset).max() < 1e-5


def test_a_failing_figure_exits_1_with_its_reason(cli, figures, tmp_path, capsys, monkeypatch):
    def broken():
        raise RuntimeError("the torus is missing")
    monkeypatch.setattr(figures, "FIGURES", tuple(f if f.number != 3 else type(f)(3, f.caption, broken)
                                                   for f in figures.FIGURES))
    monkeypatch.setattr(figures, "BY_NUMBER", {f.number: f for f in figures.FIGURES})
    assert cli.main(["figures", "--only", "3", "--out", str(tmp_path), "--resolution", "32", "32"]) == 1
    assert "figure 3 failed: RuntimeError: the torus is missing" in capsys.readouterr().err


def test_command_registered_while_enabled(cli):
    assert cli._handle is not None
