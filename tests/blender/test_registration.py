"""Enabling, disabling and enabling again leaves Blender clean."""

import bpy
import sandbox



def all_classes(addon):
    return addon.operators.classes + addon.ui.properties.classes + addon.ui.preferences.classes + \
        addon.ui.panels.classes


def registered(classes):
    return {cls.__name__ for cls in classes if cls.is_registered}


def test_disable_removes_everything_and_enable_restores_it(addon):
    classes = all_classes(addon)
    names = {cls.__name__ for cls in classes}
    assert len(names) == 7 and registered(classes) == names
    assert hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve") and hasattr(bpy.types, "VIEW3D_PT_manifold_bezier")
    draw_funcs = bpy.types.VIEW3D_MT_curve_add._dyn_ui_initialize()
    menu_entries = len(draw_funcs)
    sandbox.disable()
    try:
        assert registered(classes) == set()
        assert not hasattr(bpy.types, "MBEZIER_OT_add_sphere_curve")
        assert not hasattr(bpy.types.Object, "manifold_bezier")
        assert len(bpy.types.VIEW3D_MT_curve_add._dyn_ui_initialize()) == menu_entries - 1
        assert sandbox.MODULE not in bpy.context.preferences.addons
    finally:
        addon = sandbox.enable()
    assert registered(all_classes(addon)) == names
    assert hasattr(bpy.types.Object, "manifold_bezier")
    assert len(bpy.types.VIEW3D_MT_curve_add._dyn_ui_initialize()) == menu_entries
    sandbox.fresh_scene()
    assert bpy.ops.mbezier.add_sphere_curve() == {'FINISHED'}
