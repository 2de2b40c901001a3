"""Operators: thin glue between Blender data and the engine, one module per family."""

import bpy

from . import sphere_curves

classes = sphere_curves.classes
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)


def register():
    _register_classes()
    bpy.types.VIEW3D_MT_curve_add.append(sphere_curves.draw_add_menu)


def unregister():
    bpy.types.VIEW3D_MT_curve_add.remove(sphere_curves.draw_add_menu)
    _unregister_classes()
