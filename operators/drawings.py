"""Drawings onto a mesh: an SVG file's paths and shapes mapped round the 3D cursor through the
exponential map there, each Bézier segment carried over as a de Casteljau curve on the surface
(manifolds/mesh/drawings.py), as one Curve object on the mesh, which Cut Curve into Mesh can cut in."""

import math

import bpy
import numpy as np
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from .. import manifolds
from ..manifolds import svg_paths
from ..manifolds.mesh.drawings import Placement, angle_of, map_drawing
from .blender_io import new_curve_object
from .curve_state import place_on
from .cutting import DRAWING
from .live import WORKER
from .mesh_curves import GEODESIC_ITEMS
from .mesh_reading import read_geometry, shape_for


def write_strokes(curve, strokes):
    """The Curve datablock's splines: one POLY spline per stroke (points (k, 3), closed)."""
    curve.splines.clear()
    for points, closed in strokes:
        if closed and len(points) > 2 and np.allclose(points[0], points[-1]):
            points = points[:-1]
        spline = curve.splines.new('POLY')
        spline.points.add(len(points) - 1)
        homogeneous = np.ones((len(points), 4))
        homogeneous[:, :3] = points
        spline.points.foreach_set("co", homogeneous.ravel())
        spline.use_cyclic_u = bool(closed)
    curve.update_tag()


class MBEZIER_OT_draw_svg_on_mesh(bpy.types.Operator):
    bl_idname = "mbezier.draw_svg_on_mesh"
    bl_label = "SVG Drawing on Mesh"
    bl_description = ("Map an SVG file's paths onto the active mesh round the 3D cursor, through the surface's "
                      "exponential map there: lines become geodesics and Bézier segments de Casteljau curves on "
                      "the surface")
    bl_options = {'REGISTER', 'UNDO'}

    filepath: StringProperty(name="SVG File", subtype='FILE_PATH', description="The SVG file to draw")
    filter_glob: StringProperty(default="*.svg", options={'HIDDEN'})
    size: FloatProperty(name="Size", default=0.5, min=1e-6, subtype='DISTANCE',
                        description="How long the drawing's longer side is on the surface")
    rotation: FloatProperty(name="Rotation", default=0.0, subtype='ANGLE',
                            description="The drawing's turn about the surface's normal, from the world X axis")
    geodesic: EnumProperty(name="Geodesic", items=GEODESIC_ITEMS[:2], default='SHORTEST',
                           description="The geodesic of each segment's de Casteljau steps")
    samples: IntProperty(name="Samples", default=12, min=2, max=256,
                         description="Points per Bézier segment of the drawing")

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == 'MESH' and context.mode == 'OBJECT'

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        mesh_obj = context.active_object
        try:
            strokes = self._strokes()
            geometry = read_geometry(mesh_obj, context.evaluated_depsgraph_get())
            cursor = geometry.from_world(np.array(context.scene.cursor.location[:]))
            with WORKER.engine():
                surface = shape_for(geometry).surface
                anchor = surface.closest_points(cursor)[0][0]
                low, high = svg_paths.bounds(strokes)
                extent = float(np.max(high - low))
                if extent <= 0:
                    raise manifolds.ManifoldError(f"{self.filepath}: the drawing has no extent")
                x_axis = geometry.rotation.T @ np.array([1.0, 0.0, 0.0])
                try:
                    turn = angle_of(surface, anchor, x_axis)
                except manifolds.ManifoldError:
                    turn = angle_of(surface, anchor, geometry.rotation.T @ np.array([0.0, 1.0, 0.0])) - math.pi / 2
                placement = Placement(tuple((low + high) / 2), turn + self.rotation, self.size / extent)
                mapped = map_drawing(surface, anchor, strokes, placement, self.geodesic, self.samples)
                lines = [(surface.positions(points), closed) for points, closed in mapped]
        except (manifolds.ManifoldError, OSError) as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        obj = new_curve_object(context, f"{mesh_obj.name} Drawing")
        obj[DRAWING] = True                         # Cut Curve into Mesh takes it
        write_strokes(obj.data, lines)
        place_on(obj, mesh_obj, geometry.stretch)
        self.report({'INFO'}, f"{len(lines)} strokes drawn on {mesh_obj.name}")
        return {'FINISHED'}

    def _strokes(self):
        if not self.filepath:
            raise manifolds.ManifoldError("choose an SVG file")
        with open(bpy.path.abspath(self.filepath), encoding="utf-8") as file:
            return svg_paths.read_svg(file.read())


classes = (MBEZIER_OT_draw_svg_on_mesh,)
