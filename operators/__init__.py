"""Operators: thin glue between Blender data and the engine, one module per family."""

import bpy

from . import (control_edits, cutting, draw_tool, drawings, edit_tool, freeze, live, mesh_curves, motions, nets,
               sphere_curves, surfaces, tensors)

classes = (sphere_curves.classes + mesh_curves.classes + draw_tool.classes + edit_tool.classes + control_edits.classes
           + freeze.classes + live.classes + surfaces.classes + motions.classes + tensors.classes + nets.classes
           + cutting.classes + drawings.classes)
_register_classes, _unregister_classes = bpy.utils.register_classes_factory(classes)
HANDLERS = (surfaces.follow_sources, live.follow_meshes, motions.follow_poses, tensors.follow_ellipsoids,
            drawings.follow_drawings)
#: Undo, redo and file loading change the curves under the worker thread: its results are dropped.
RESETS = ("undo_post", "redo_post", "load_pre")


def register():
    _register_classes()
    bpy.app.handlers.depsgraph_update_post.extend(HANDLERS)
    for event in RESETS:
        getattr(bpy.app.handlers, event).append(live.drop_updates)
    bpy.app.handlers.load_post.append(live.after_load)


def unregister():
    live.unregister()
    drawings.unregister()
    bpy.app.handlers.load_post.remove(live.after_load)
    for event in RESETS:
        getattr(bpy.app.handlers, event).remove(live.drop_updates)
    for handler in HANDLERS:
        bpy.app.handlers.depsgraph_update_post.remove(handler)
    _unregister_classes()
