"""The extension's entries in Blender's menus."""

import bpy

from ..operators import surfaces


def draw_curve_add_menu(menu, context):
    """Add > Curve in Object Mode (in Edit Mode the menu adds to the edited curve): a curve on the
    sphere, a curve on the active mesh, the draw tool."""
    if context.mode != 'OBJECT':
        return
    layout = menu.layout
    layout.operator("mbezier.add_sphere_curve", icon='SPHERE')
    layout.operator("mbezier.add_mesh_curve", icon='OUTLINER_OB_CURVE')
    layout.operator("mbezier.draw_on_mesh", icon='GREASEPENCIL')
    layout.operator("mbezier.draw_svg_on_mesh", icon='FILE_IMAGE')
    layout.operator("mbezier.draw_grease_pencil_on_mesh", icon='OUTLINER_OB_GREASEPENCIL')


def draw_vertex_menu(menu, context):
    """Edit Mode's Vertex menu: a curve through the vertices selected one by one."""
    menu.layout.separator()
    menu.layout.operator("mbezier.add_mesh_curve", text="Curve on Mesh Through Selected", icon='OUTLINER_OB_CURVE')


def draw_mesh_add_menu(menu, context):
    """Add > Mesh in Object Mode (in Edit Mode the menu adds to the edited mesh): the canal, ruled and
    developable surfaces."""
    if context.mode != 'OBJECT':
        return
    for kind, label, _ in surfaces.KIND_ITEMS:
        menu.layout.operator("mbezier.add_surface", text=label, icon='MESH_CYLINDER').kind = kind


MENUS = ((bpy.types.VIEW3D_MT_curve_add, draw_curve_add_menu),
         (bpy.types.VIEW3D_MT_edit_mesh_vertices, draw_vertex_menu),
         (bpy.types.VIEW3D_MT_mesh_add, draw_mesh_add_menu))


def register():
    for menu, draw in MENUS:
        menu.append(draw)


def unregister():
    for menu, draw in reversed(MENUS):
        menu.remove(draw)
