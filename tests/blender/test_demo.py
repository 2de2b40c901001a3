"""The main job: the demo figures render headlessly and show something."""

import numpy as np

import bpy
import render_demo


def test_demo_figures_render(addon, tmp_path):
    paths = render_demo.render_demo(str(tmp_path), resolution=(160, 120))
    assert [p.rsplit("/", 1)[-1] for p in paths] == ["sphere_bezier.png", "spd_ellipsoids.png", "surfaces.png",
                                                        "curves_on_a_sculpt.png"]
    for path in paths:
        image = bpy.data.images.load(path)
        assert tuple(image.size) == (160, 120)
        pixels = np.empty(160 * 120 * 4, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        rgb = pixels.reshape(-1, 4)[:, :3]
        # the figure is not a blank frame: the curve's red or the tensors' colours are there
        assert rgb.std() > 0.05
        assert np.any((rgb[:, 0] > rgb[:, 2] + 0.2)) or np.any(rgb[:, 2] > rgb[:, 0] + 0.2)
        bpy.data.images.remove(image)
