"""Bézier curves on the unit sphere S² (Example 15 and Example 12), as Curve objects."""

import contextlib

import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from .. import manifolds
from .blender_io import (addon_preferences, checked_values, new_curve_object, object_locations, read_vectors,
                         write_polyline, write_vectors)

SPHERE = manifolds.Sphere(2)

SEGMENT_ITEMS = (
    ('GEODESIC', "Geodesic", "Great-circle arcs, the shortest way round the sphere (Example 15)"),
    ('TANGENT_PROJECTION', "Tangent Projection",
     "A step in the tangent plane, dropped back onto the sphere (Example 15): the same arcs at another pace; "
     "neighbouring control points must be less than 90° apart"),
    ('STEREOGRAPHIC', "Stereographic",
     "Straight lines in the stereographic plane, mapped onto the sphere (Example 12): a rational curve; keep it "
     "away from the north pole"),
)
EVALUATION_ITEMS = (
    ('DIRECT', "Direct", "The curve's points at evenly spaced parameters, each by the de Casteljau algorithm "
                         "(Definition 2)"),
    ('SUBDIVISION', "Subdivision", "Halve the control polygon again and again (2^depth + 1 points per segment)"),
    ('INTERPOLATE', "Interpolate", "A curve through every control point (Aitken's variant); on meshes it needs the "
                                   "Straightest geodesic, which goes on past its end points"),
)

# Four directions whose neighbours are under 90° apart, so that every segment type is defined.
DEFAULT_DIRECTIONS = ((1.0, -0.55, 0.35), (0.15, -0.35, 1.0), (0.85, 0.75, 0.45), (-0.05, 0.85, 0.6))


def segment_function(segment):
    return {'GEODESIC': SPHERE.geodesic, 'TANGENT_PROJECTION': SPHERE.tangent_projection,
            'STEREOGRAPHIC': SPHERE.stereographic_segment}[segment]


def evaluate_sphere_curve(directions, segment, evaluation, samples, depth, radius):
    """The curve's points (k, 3) on the sphere of `radius`; raises manifolds.ManifoldError."""
    phi = segment_function(segment)
    controls = SPHERE.from_directions(directions, "control directions")
    if evaluation == 'SUBDIVISION':
        points = manifolds.trace_by_subdivision(phi, controls, depth)
    elif evaluation == 'INTERPOLATE':
        points = manifolds.aitken(phi, controls, np.linspace(0.0, 1.0, samples))
    else:
        points = manifolds.bezier(phi, controls, np.linspace(0.0, 1.0, samples))
    return radius * points


@contextlib.contextmanager
def updates_suspended(settings):
    """Set several settings without rebuilding the curve after each one."""
    settings.building = True
    try:
        yield settings
    finally:
        settings.building = False


def rebuild(obj):
    """Re-evaluate a sphere curve object from the settings stored on it; returns an error text
    (also kept in settings.status) or "" on success. The last good curve stays on failure."""
    settings = obj.manifold_bezier
    checked_values(settings, ("segment", "evaluation", "samples", "depth", "radius"))
    try:
        points = evaluate_sphere_curve(read_vectors(settings.controls), settings.segment,
                                       settings.evaluation, settings.samples, settings.depth,
                                       settings.radius)
    except manifolds.ManifoldError as error:
        settings.status = str(error)
        return settings.status
    write_polyline(obj.data, points)
    settings.status = ""
    return ""


class MBEZIER_OT_add_sphere_curve(bpy.types.Operator):
    bl_idname = "mbezier.add_sphere_curve"
    bl_label = "Sphere Bézier Curve"
    bl_description = "Add a Bézier curve on a sphere, from the directions of the selected empties or from default points"
    bl_options = {'REGISTER', 'UNDO'}

    segment: EnumProperty(name="Segment", items=SEGMENT_ITEMS, default='GEODESIC',
                          description="How the curve goes from point to point on the sphere")
    evaluation: EnumProperty(name="Evaluation", items=EVALUATION_ITEMS, default='DIRECT',
                             description="How the points of the curve are found")
    samples: IntProperty(name="Samples", default=64, min=2, soft_max=1024, max=100000,
                         description="Points along the curve (Direct and Interpolate)")
    depth: IntProperty(name="Subdivision Depth", default=6, min=0, max=16,
                       description="How many times the control polygon is halved: 2^depth + 1 points")
    radius: FloatProperty(name="Radius", default=1.0, min=1e-6, subtype='DISTANCE',
                          description="Radius of the sphere round the world origin")
    bevel_depth: FloatProperty(name="Bevel Depth", default=0.01, min=0.0, subtype='DISTANCE',
                               description="Radius of the tube drawn along the curve (new curves: 1% of the sphere's)")
    use_empties: BoolProperty(name="From Selected Empties", default=True,
                              description="Use the directions of the selected empties (sorted by name) "
                                          "as control points; otherwise the default points")

    def _apply_preferences(self, context):
        """Options the caller did not set take the defaults from the preferences."""
        preferences = addon_preferences(context)
        if preferences is None:
            return
        for name in ("segment", "evaluation", "samples"):
            if not self.properties.is_property_set(name):
                setattr(self, name, getattr(preferences, f"default_{name}"))

    def _directions(self, context):
        empties = sorted((o for o in context.selected_objects if o.type == 'EMPTY'), key=lambda o: o.name)
        if not self.use_empties or not empties:
            return np.array(DEFAULT_DIRECTIONS, dtype=np.float64), "default points"
        if len(empties) < 2:
            raise manifolds.ManifoldError("select at least two empties (or none, for the default points)")
        return object_locations(empties), f"{len(empties)} empties"

    def execute(self, context):
        self._apply_preferences(context)
        try:
            directions, source = self._directions(context)
            points = evaluate_sphere_curve(directions, self.segment, self.evaluation, self.samples,
                                           self.depth, self.radius)
        except manifolds.ManifoldError as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        if not self.properties.is_property_set("bevel_depth"):
            self.bevel_depth = 0.01 * self.radius                # scales with the sphere
        obj = new_curve_object(context, "Sphere Bézier", self.bevel_depth)
        with updates_suspended(obj.manifold_bezier) as settings:
            settings.kind = 'SPHERE'
            for name in ("segment", "evaluation", "samples", "depth", "radius"):
                setattr(settings, name, getattr(self, name))
            write_vectors(settings.controls, SPHERE.from_directions(directions))
        write_polyline(obj.data, points)
        self.report({'INFO'}, f"Sphere Bézier curve of {len(points)} points from {source}")
        return {'FINISHED'}


classes = (MBEZIER_OT_add_sphere_curve,)
