"""The sidebar tab of the 3D viewport."""

import textwrap

import bpy

from ..operators import live
from ..operators.blender_io import addon_preferences
from ..operators.mesh_curves import draw_evaluation


class SidebarPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Manifold Bézier"


def paragraph(layout, context, text, icon):
    """A long message as lines that fit the sidebar (a label would cut it off)."""
    width = max(20, int((context.region.width if context.region else 300) / 7))
    column = layout.column(align=True)
    for i, line in enumerate(textwrap.wrap(text, width)):
        column.label(text=line, icon=icon if i == 0 else 'BLANK1')


def managed(context, object_type, settings_name):
    """The active object's settings if it is a Manifold Bézier object of this type, else None."""
    obj = context.active_object
    if obj is None or obj.type != object_type:
        return None
    settings = getattr(obj, settings_name)
    return settings if settings.kind != 'NONE' else None


def updating_row(layout, obj, geodesic, what="curve"):
    """How far an update of the object (a `what`) in the worker thread is, with Cancel (nothing
    when none)."""
    if not live.updating(obj):
        return
    row = layout.row()
    done = live.progress_of(obj)
    exact_next = geodesic == 'SHORTEST' and done >= live.FAST_SHARE
    row.label(text=f"Locally shortest shown, exact {what} {done:.0%}" if exact_next else f"Updating… {done:.0%}",
              icon='TIME')
    row.operator("mbezier.cancel_updates", text="Cancel", icon='CANCEL')


class VIEW3D_PT_manifold_bezier(SidebarPanel, bpy.types.Panel):
    bl_label = "Manifold Bézier"

    def draw_header(self, context):
        preferences = addon_preferences(context)
        if preferences is not None:
            self.layout.prop(preferences, "show_control_polygon", text="", icon='OVERLAY')

    def draw(self, context):
        layout = self.layout
        layout.operator("mbezier.draw_on_mesh", icon='GREASEPENCIL')
        layout.operator("mbezier.add_mesh_curve", icon='OUTLINER_OB_CURVE')
        layout.operator("mbezier.draw_svg_on_mesh", icon='FILE_IMAGE')
        layout.operator("mbezier.draw_grease_pencil_on_mesh", icon='OUTLINER_OB_GREASEPENCIL')
        layout.operator("mbezier.add_sphere_curve", icon='SPHERE')
        layout.operator("mbezier.add_surface", text="Canal Surface", icon='MESH_CYLINDER').kind = 'CANAL'
        layout.operator("mbezier.add_surface", text="Ruled Surface", icon='MESH_GRID').kind = 'RULED'
        layout.operator("mbezier.add_surface", text="Tangent Developable", icon='MESH_GRID').kind = 'DEVELOPABLE'
        layout.operator("mbezier.bake_motion", icon='ANIM')
        layout.operator("mbezier.add_tensor_curve", icon='META_ELLIPSOID').source = 'OBJECTS'
        layout.operator("mbezier.add_tensor_curve", text="Tensors From File", icon='FILE').source = 'FILE'
        layout.operator("mbezier.add_chebyshev_net", icon='MESH_UVSPHERE')
        settings = managed(context, 'CURVE', "manifold_bezier")
        if settings is None:
            if managed(context, 'MESH', "manifold_bezier_surface") is None:
                layout.label(text="Select a Manifold Bézier curve or surface to edit it")
            return
        obj = context.active_object
        layout.use_property_split = True
        if settings.kind == 'MESH' and settings.mirror_of is not None:
            paragraph(layout, context, f"Mirror of {settings.mirror_of.name} across {settings.mirror_axes}: it "
                      "follows that curve, so edit that one", 'MOD_MIRROR')
            layout = layout.column()
            layout.enabled = False
        if settings.kind == 'MESH':
            layout.prop(settings, "mesh")
            layout.prop(settings, "geodesic")
        else:
            layout.prop(settings, "segment")
        if settings.kind == 'MESH':
            draw_evaluation(layout, settings)
        else:
            layout.prop(settings, "evaluation")
        layout.prop(settings, "depth" if settings.evaluation == 'SUBDIVISION' else "samples")
        if settings.kind == 'MESH':
            layout.prop(settings, "layout")
            if settings.layout != 'SINGLE':
                layout.prop(settings, "degree")
            layout.prop(settings, "cyclic")
            layout.prop(settings, "offset")
            if settings.mirror_of is None:
                layout.row(heading="Mirror").prop(settings, "mirror", expand=True)
        else:
            layout.prop(settings, "radius")
        layout.prop(obj.data, "bevel_depth")
        if settings.kind == 'MESH':
            updating_row(layout, obj, settings.geodesic)
        if settings.status:
            paragraph(layout, context, settings.status, 'ERROR')
        if settings.note:
            paragraph(layout, context, settings.note, 'INFO')


class VIEW3D_PT_manifold_bezier_controls(SidebarPanel, bpy.types.Panel):
    bl_label = "Control Points"
    bl_parent_id = "VIEW3D_PT_manifold_bezier"

    @classmethod
    def poll(cls, context):
        return managed(context, 'CURVE', "manifold_bezier") is not None

    def draw(self, context):
        settings = context.active_object.manifold_bezier
        column = self.layout.column(align=True)
        for index, point in enumerate(settings.controls):
            row = column.row(align=True)
            row.prop(point, "co", text=f"p{index}")
            if settings.kind == 'MESH':
                row.operator("mbezier.insert_control", text="", icon='ADD').index = index
                row.operator("mbezier.delete_control", text="", icon='X').index = index
        if settings.kind == 'MESH':
            self.layout.operator("mbezier.edit_on_mesh", icon='CURVE_BEZCURVE')
        self.layout.operator("mbezier.rebuild_curve", icon='FILE_REFRESH')
        row = self.layout.row(align=True, heading="Freeze")
        for target, label, icon in (('CURVE', "Curve", 'OUTLINER_OB_CURVE'), ('MESH', "Mesh", 'OUTLINER_OB_MESH'),
                                    ('GREASE_PENCIL', "Stroke", 'OUTLINER_OB_GREASEPENCIL')):
            row.operator("mbezier.freeze_curve", text=label, icon=icon).target = target
        if settings.kind == 'MESH':
            row = self.layout.row(align=True, heading="Into Mesh")
            row.operator("mbezier.cut_curve_into_mesh", text="Cut", icon='MOD_EDGESPLIT')
            row.operator("mbezier.geodesic_band", text="Band", icon='MOD_VERTEX_WEIGHT')


class VIEW3D_PT_manifold_bezier_surface(SidebarPanel, bpy.types.Panel):
    bl_label = "Surface"
    bl_parent_id = "VIEW3D_PT_manifold_bezier"

    @classmethod
    def poll(cls, context):
        return managed(context, 'MESH', "manifold_bezier_surface") is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.active_object.manifold_bezier_surface
        layout.prop(settings, "kind")
        layout.prop(settings, "samples")
        layout.prop(settings, "sides", text="Sides" if settings.kind == 'CANAL' else "Points Along Rulings")
        if settings.kind == 'CANAL':
            layout.prop(settings, "spine")
            layout.prop(settings, "radius")
            layout.prop(settings, "caps")
            layout.prop(settings, "use_directions")
        else:
            layout.prop(settings, "s_min")
            layout.prop(settings, "s_max")
            row = layout.row()
            row.enabled = False
            row.prop(settings, "developability")
        followed = sum(c.source is not None for c in settings.controls)
        layout.label(text=f"{len(settings.controls)} control points, {followed} following empties")
        if settings.status:
            paragraph(layout, context, settings.status, 'ERROR')
        if settings.note:
            paragraph(layout, context, settings.note, 'INFO')


class VIEW3D_PT_manifold_bezier_analytic(SidebarPanel, bpy.types.Panel):
    """An empty as an exact sphere or torus for curves (Fig. 1's analytic torus)."""
    bl_label = "Analytic Surface"

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == 'EMPTY'

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        shape = context.active_object.manifold_bezier_analytic
        layout.prop(shape, "shape")
        if shape.shape == 'SPHERE':
            layout.prop(shape, "radius")
        elif shape.shape == 'TORUS':
            layout.prop(shape, "major_radius")
            layout.prop(shape, "minor_radius")
        if shape.shape != 'NONE':
            layout.operator("mbezier.add_mesh_curve", text="Curve on It", icon='OUTLINER_OB_CURVE')


class VIEW3D_PT_manifold_bezier_motion(SidebarPanel, bpy.types.Panel):
    bl_label = "Rigid Motion"
    bl_parent_id = "VIEW3D_PT_manifold_bezier"

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.manifold_bezier_motion.kind != 'NONE'

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.active_object.manifold_bezier_motion
        for name in ("geometry", "evaluation", "frame_start", "frame_end", "trail_count"):
            layout.prop(settings, name)
        followed = sum(c.source is not None for c in settings.controls)
        layout.label(text=f"{len(settings.controls)} key poses, {followed} following objects")
        column = layout.column(align=True)
        for index, pose in enumerate(settings.controls):
            row = column.row(align=True)
            row.label(text=pose.source.name if pose.source is not None else f"Pose {index} (frame {pose.frame:g})")
            row.enabled = pose.source is None
            row.prop(pose, "location", text="")
        layout.operator("mbezier.update_motion", icon='FILE_REFRESH')
        if settings.status:
            paragraph(layout, context, settings.status, 'ERROR')


class VIEW3D_PT_manifold_bezier_tensors(SidebarPanel, bpy.types.Panel):
    bl_label = "Tensor Ellipsoids"
    bl_parent_id = "VIEW3D_PT_manifold_bezier"

    @classmethod
    def poll(cls, context):
        return managed(context, 'MESH', "manifold_bezier_tensors") is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.active_object.manifold_bezier_tensors
        for name in ("segment", "evaluation", "count", "size"):
            layout.prop(settings, name)
        followed = sum(c.source is not None for c in settings.controls)
        layout.label(text=f"{len(settings.controls)} control ellipsoids, {followed} following objects")
        if settings.filepath:
            layout.label(text=f"From {bpy.path.basename(settings.filepath)}", icon='FILE')
        if settings.status:
            paragraph(layout, context, settings.status, 'ERROR')


class VIEW3D_PT_manifold_bezier_drawing(SidebarPanel, bpy.types.Panel):
    bl_label = "Drawing on Mesh"
    bl_parent_id = "VIEW3D_PT_manifold_bezier"

    @classmethod
    def poll(cls, context):
        return managed(context, 'CURVE', "manifold_bezier_drawing_settings") is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        settings = context.active_object.manifold_bezier_drawing_settings
        for name in ("mesh", "anchor", "size", "rotation", "geodesic", "samples"):
            layout.prop(settings, name)
        updating_row(layout, context.active_object, settings.geodesic, "drawing")
        if settings.kind == 'GPENCIL':
            layout.prop(settings, "pencil")
            layout.prop(settings, "plane")
        if settings.source:
            layout.label(text=f"From {bpy.path.basename(settings.source) or settings.source}", icon='FILE')
        if settings.anchor is None and not settings.status:       # deleted since it last mapped
            paragraph(layout, context, "the drawing's anchor is gone: choose another object as its anchor", 'ERROR')
        if settings.status:
            paragraph(layout, context, settings.status, 'ERROR')


classes = (VIEW3D_PT_manifold_bezier, VIEW3D_PT_manifold_bezier_controls, VIEW3D_PT_manifold_bezier_surface,
           VIEW3D_PT_manifold_bezier_analytic, VIEW3D_PT_manifold_bezier_motion, VIEW3D_PT_manifold_bezier_tensors,
           VIEW3D_PT_manifold_bezier_drawing)
register, unregister = bpy.utils.register_classes_factory(classes)
