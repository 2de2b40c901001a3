"""Figure 9: a bi-cubic Chebyshev net on the 2-sphere and its K-surface (Section 4), made by the
Chebyshev Net and K-Surface tool: the net's first row and column are two cubic Bézier curves on S²,
its quads geodesic parallelograms, and the surface of curvature −1 has it as its Gauss map."""

import math

import bpy
from mathutils import Vector

from . import stage

NET, SURFACE, SPHERE = (0.2, 0.45, 0.8), (0.95, 0.65, 0.2), (0.92, 0.92, 0.9)


def figure_9(resolution=24):
    """The net drawn as its edges on a pale sphere (left), the K-surface (right)."""
    result = bpy.ops.mbezier.add_chebyshev_net(resolution=resolution, radius=1.0, scale=1.8)
    if result != {'FINISHED'}:
        raise RuntimeError(f"Chebyshev Net and K-Surface did not finish ({result})")
    net, surface = bpy.data.objects["Chebyshev Net"], bpy.data.objects["K-Surface"]
    wire = net.modifiers.new("Edges", 'WIREFRAME')
    wire.thickness, wire.use_even_offset = 0.014, False        # even offset spikes at the net's narrow corners
    stage.paint(net, NET, "Chebyshev net")
    sphere = stage.marker("Sphere", (0.0, 0.0, 0.0), 0.99, SPHERE)
    stage.paint(stage.shade_smooth(surface), SURFACE, "K-surface")
    # the net (round (1, 1, 1.4) on S²) turned to face the camera, the K-surface turned to show its span
    for obj in (net, sphere):
        obj.location, obj.rotation_euler = (-1.5, 0.0, 0.0), (0.0, 0.0, -0.75 * math.pi)
    surface.rotation_euler = (0.0, 0.0, -0.25 * math.pi)
    bpy.context.view_layer.update()
    middle = sum((surface.matrix_world @ Vector(corner) for corner in surface.bound_box), Vector()) / 8
    surface.location += Vector((1.4, 0.0, 0.2)) - middle
    stage.camera((0.0, -6.5, 3.0), target=(0.0, 0.0, 0.2), lens=36)
