"""Operators: thin glue between Blender data and the engine, one module per family."""

import bpy

from . import mesh_curves, sphere_curves, surfaces

classes = sphere_curves.classes + mesh_curves.classes + surfaces.classes
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)
MENUS = ((bpy.types.VIEW3D_MT_curve_add, sphere_curves.draw_add_menu),
         (bpy.types.VIEW3D_MT_curve_add, mesh_curves.draw_add_menu),
         (bpy.types.VIEW3D_MT_edit_mesh_vertices, mesh_curves.draw_vertex_menu),
         (bpy.types.VIEW3D_MT_mesh_add, surfaces.draw_add_menu))
HANDLERS = (surfaces.follow_sources, mesh_curves.follow_meshes)
#: Undo, redo and file loading change the curves under the worker thread: its results are dropped.
RESETS = ("undo_post", "redo_post", "load_pre")


def register():
    _register_classes()
    for menu, draw in MENUS:
        menu.append(draw)
    bpy.app.handlers.depsgraph_update_post.extend(HANDLERS)
    for event in RESETS:
        getattr(bpy.app.handlers, event).append(mesh_curves.drop_updates)
    mesh_curves.add_overlay()


def unregister():
    mesh_curves.remove_overlay()
    mesh_curves.WORKER.close()
    if bpy.app.timers.is_registered(mesh_curves.apply_finished):
        bpy.app.timers.unregister(mesh_curves.apply_finished)
    for event in RESETS:
        getattr(bpy.app.handlers, event).remove(mesh_curves.drop_updates)
    for handler in HANDLERS:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
    for menu, draw in reversed(MENUS):
        menu.remove(draw)
    _unregister_classes()
