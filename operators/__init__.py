"""Operators: thin glue between Blender data and the engine, one module per family."""

import bpy

from . import sphere_curves, surfaces

classes = sphere_curves.classes + surfaces.classes
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.VIEW3D_MT_curve_add.append(sphere_curves.draw_add_menu)
    bpy.types.VIEW3D_MT_mesh_add.append(surfaces.draw_add_menu)
    bpy.app.handlers.depsgraph_update_post.append(surfaces.follow_sources)


def unregister():
    bpy.app.handlers.depsgraph_update_post.remove(surfaces.follow_sources)
    bpy.types.VIEW3D_MT_mesh_add.remove(surfaces.draw_add_menu)
    bpy.types.VIEW3D_MT_curve_add.remove(sphere_curves.draw_add_menu)
    _unregister_classes()
