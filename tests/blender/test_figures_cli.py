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
    status = cli.main(["figures", "--only", "2,3,7", "--out", str(tmp_path), "--resolution", "96", "64",
                       "--samples", "1"])
    out = capsys.readouterr().out
    assert status == 0
    assert "figure 2 (1 of 3)" in out and "skipped" in out        # not available yet: said, not failed
    assert "figure 3 (2 of 3)" in out and "figure 7 (3 of 3)" in out
    assert "2 rendered, 1 not yet available, 0 failed" in out
    assert not (tmp_path / "figure_2.png").exists()
    for number in (3, 7):
        rgb = _image(tmp_path / f"figure_{number}.png", (96, 64))
        assert rgb.std() > 0.05                                    # not a blank frame
        assert (tmp_path / f"figure_{number}.blend").stat().st_size > 0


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
