"""A Chebyshev net on the sphere and its K-surface as meshes (Section 4, Fig. 9; manifolds.nets).

The net's first row and column are two Bézier curves on S² sharing their first point: default
bi-cubic control points, or seven selected empties in name order (the shared point, the row's
three others, the column's three others; each gives the direction of its location from the
world origin). The net is filled by geodesic parallelograms and the K-surface integrated from it
as its Gauss map (Pinkall 2008)."""

import bpy
import numpy as np
from bpy.props import BoolProperty, FloatProperty, IntProperty

from .. import manifolds
from ..manifolds import nets, surfaces
from .blender_io import add_object, object_locations, write_polygons

DEFAULT_ROW = ((0.0, 0.0, 1.0), (0.8, 0.2, 1.0), (1.5, -0.2, 0.6), (1.0, 0.3, -0.1))
DEFAULT_COLUMN = ((0.0, 0.0, 1.0), (0.2, 0.8, 1.0), (-0.2, 1.5, 0.6), (0.3, 1.0, -0.1))


def build(row_directions, column_directions, resolution, radius, scale):
    """(net vertices, K-surface vertices, quads, UVs per corner): the net on the sphere of `radius`
    and the K-surface of Gaussian curvature −1/scale²."""
    s2 = manifolds.Sphere(2)
    row = s2.from_directions(row_directions)
    column = s2.from_directions(column_directions)
    net = nets.bezier_chebyshev_net(row, column, resolution)
    surface = scale * nets.k_surface(net)
    rows, columns = net.shape[:2]
    faces = surfaces.grid_faces(rows, columns)
    uvs = surfaces.grid_uvs(rows, columns).reshape(-1, 2)
    return radius * net.reshape(-1, 3), surface.reshape(-1, 3), list(faces), uvs


class MBEZIER_OT_add_chebyshev_net(bpy.types.Operator):
    bl_idname = "mbezier.add_chebyshev_net"
    bl_label = "Chebyshev Net and K-Surface"
    bl_description = ("Add a Chebyshev net on a sphere, filled from two Bézier curves on it (default points, or "
                      "seven selected empties), and the surface of constant negative curvature whose normals "
                      "it is (a K-surface)")
    bl_options = {'REGISTER', 'UNDO'}

    resolution: IntProperty(name="Resolution", default=32, min=1, soft_max=128, max=1024,
                            description="Quads along each side of the net")
    radius: FloatProperty(name="Sphere Radius", default=1.0, min=1e-6, subtype='DISTANCE',
                          description="Radius of the sphere the net lies on")
    scale: FloatProperty(name="Surface Scale", default=1.0, min=1e-6, subtype='DISTANCE',
                         description="Size of the K-surface (its Gaussian curvature is −1 / scale²)")
    use_empties: BoolProperty(name="From Selected Empties", default=False,
                              description="Seven selected empties in name order: the shared first point, three "
                                          "more of the first row, three more of the first column")

    def directions(self, context):
        if not self.use_empties:
            return np.array(DEFAULT_ROW), np.array(DEFAULT_COLUMN)
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if len(empties) != 7:
            raise manifolds.ManifoldError(f"select seven empties (the shared point, three of the row, three of the "
                                          f"column, in name order), got {len(empties)}")
        points = object_locations(empties)
        return points[:4], np.concatenate([points[:1], points[4:]])

    def execute(self, context):
        try:
            row, column = self.directions(context)
            net, surface, faces, uvs = build(row, column, self.resolution, self.radius, self.scale)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        for name, vertices in (("Chebyshev Net", net), ("K-Surface", surface)):
            obj = add_object(context, name, bpy.data.meshes.new(name))
            write_polygons(obj.data, vertices, faces, uvs)
        return {'FINISHED'}


classes = (MBEZIER_OT_add_chebyshev_net,)
