"""Enabling, disabling and enabling again leaves Blender clean."""

import bpy
import sandbox


def all_classes(addon):
    return (addon.operators.classes + addon.ui.properties.classes + addon.ui.motion_properties.classes
            + addon.ui.tensor_properties.classes + addon.ui.drawing_properties.classes
            + addon.ui.preferences.classes + addon.ui.panels.classes)


def registered(classes):
    return {cls.__name__ for cls in classes if cls.is_registered}


def hooks():
    """How many draw functions the two Add menus and the Edit Mode Vertex menu have, and
    depsgraph, undo, redo, load_pre and load_post handlers."""
    return (len(bpy.types.VIEW3D_MT_curve_add._dyn_ui_initialize()),
            len(bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()),
            len(bpy.types.VIEW3D_MT_edit_mesh_vertices._dyn_ui_initialize()),
            len(bpy.app.handlers.depsgraph_update_post), len(bpy.app.handlers.undo_post),
            len(bpy.app.handlers.redo_post), len(bpy.app.handlers.load_pre), len(bpy.app.handlers.load_post))


#: What the extension adds to each of `hooks()`: its curves in Add > Curve, surfaces in Add > Mesh, a
#: curve through the selection in Vertex, the surfaces', the mesh curves', the motions', the tensors' and
#: the drawings' handlers, and the worker thread's reset on undo, redo and file loading, and the check of a loaded file.
OURS = (1, 1, 1, 5, 1, 1, 1, 1)


def test_disable_removes_everything_and_enable_restores_it(addon):
    classes = all_classes(addon)
    names = {cls.__name__ for cls in classes}
    assert registered(classes) == names
    assert hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve") and hasattr(bpy.types, "VIEW3D_PT_manifold_bezier")
    enabled_hooks = hooks()
    sandbox.disable()
    try:
        assert registered(classes) == set()
        assert not hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve")
        assert not hasattr(bpy.types.Object, "manifold_bezier")
        assert not hasattr(bpy.types.Object, "manifold_bezier_surface")
        assert not hasattr(bpy.types.Object, "manifold_bezier_motion")
        assert not hasattr(bpy.types.Object, "manifold_bezier_tensors")
        assert hooks() == tuple(count - ours for count, ours in zip(enabled_hooks, OURS))
        assert sandbox.MODULE not in bpy.context.preferences.addons
    finally:
        addon = sandbox.enable()
    assert registered(all_classes(addon)) == names
    assert hasattr(bpy.types.Object, "manifold_bezier") and hasattr(bpy.types.Object, "manifold_bezier_surface")
    assert hasattr(bpy.types.Object, "manifold_bezier_motion")
    assert hooks() == enabled_hooks
    sandbox.fresh_scene()
    assert bpy.ops.mbezier.add_sphere_curve() == {'FINISHED'}
