"""Issue 18 §5: the viewport tools. The edit tool drags control points over the surface, inserts
one where a click meets the curve and deletes the one under X; both tools pass every navigation
event of the user's keymap through (an emulated three-button mouse's Alt+click, trackpad gestures).

Background Blender sends no events and has no region to cast rays from: these tests drive the
tools' sessions with synthetic events and world rays, which is all the modal operators add to
them (turning the mouse position into a ray, the header text, the undo step Blender takes when
the operator finishes)."""

import sys
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
import sandbox
from mathutils import Vector

from scene_helpers import world_curve_points
from test_mesh_curve_ops import activate, add_curve, curve_points, evaluated_surface, ring_empties, stored_positions
from test_mesh_curve_ops import torus  # noqa: F401  (the fixture)


def extension(module):
    return sys.modules[f"{sandbox.MODULE}.{module}"]


DOWN = Vector((0.0, 0.0, -1.0))


def above(position):
    """A ray straight down onto a point of the torus' upper half."""
    return Vector((position[0], position[1], position[2] + 2.0)), DOWN


def event(kind, value='PRESS', **modifiers):
    return SimpleNamespace(type=kind, value=value, shift=modifiers.get("shift", False),
                           ctrl=modifiers.get("ctrl", False), alt=modifiers.get("alt", False),
                           oskey=modifiers.get("oskey", False))


@pytest.fixture
def emulated_keymap(addon):
    """A custom keymap with a trackpad that binds Alt+click to orbit and Shift+Alt+click to pan
    directly (with Blender's own Emulate 3 Button Mouse, Alt+click reaches tools as a middle
    click instead), trackpad gestures to pan and zoom, plain clicks to select."""
    keyconfigs = bpy.context.window_manager.keyconfigs
    keyconfig = keyconfigs.new("Emulated three-button mouse")
    keymap = keyconfig.keymaps.new("3D View", space_type='VIEW_3D')
    keymap.keymap_items.new("view3d.rotate", 'LEFTMOUSE', 'PRESS', alt=True)
    keymap.keymap_items.new("view3d.move", 'LEFTMOUSE', 'PRESS', alt=True, shift=True)
    keymap.keymap_items.new("view3d.move", 'TRACKPADPAN', 'ANY', shift=True)
    keymap.keymap_items.new("view3d.rotate", 'TRACKPADPAN', 'ANY')
    keymap.keymap_items.new("view3d.zoom", 'TRACKPADZOOM', 'ANY')
    keymap.keymap_items.new("view3d.select", 'LEFTMOUSE', 'CLICK')
    yield extension("operators.viewport_keys").navigation_items(keyconfig)
    keyconfigs.remove(keyconfig)


def test_the_draw_tool_passes_every_navigation_of_the_keymap(torus, emulated_keymap):
    """Alt+click orbits (no point placed), Shift+Alt+click pans, trackpad pans and zooms pass
    through; a plain click places a point; Enter finishes, Esc cancels."""
    session = extension("operators.draw_tool").PickSession(torus, bpy.context.evaluated_depsgraph_get())
    ray = lambda: above((1.0, 0.0, 0.35))                                    # noqa: E731
    for navigation in (event('LEFTMOUSE', alt=True), event('LEFTMOUSE', alt=True, shift=True),
                       event('TRACKPADPAN', 'NOTHING'), event('TRACKPADPAN', 'NOTHING', shift=True),
                       event('TRACKPADZOOM', 'NOTHING'), event('NDOF_MOTION', 'NOTHING')):
        assert session.handle(navigation, ray, emulated_keymap) == 'PASS_THROUGH'
    assert session.points == []
    assert session.handle(event('LEFTMOUSE'), ray, emulated_keymap) == 'RUNNING_MODAL'
    assert session.handle(event('LEFTMOUSE', 'RELEASE'), ray, emulated_keymap) == 'RUNNING_MODAL'
    assert len(session.points) == 1
    assert session.handle(event('MIDDLEMOUSE'), ray, emulated_keymap) == 'RUNNING_MODAL'   # not in this keymap
    assert session.handle(event('RET'), ray, emulated_keymap) == 'FINISH'
    assert session.handle(event('ESC'), ray, emulated_keymap) == 'CANCEL'
    # without a keymap (as in background mode) the middle mouse button and the wheel still navigate
    assert session.handle(event('MIDDLEMOUSE'), ray, []) == 'PASS_THROUGH'
    assert session.handle(event('WHEELUPMOUSE'), ray, []) == 'PASS_THROUGH'


def test_blenders_own_keymap_navigates_with_the_middle_mouse_button_and_wheel(addon):
    """Blender's default keymap, built for a user with Emulate 3 Button Mouse (into a keyconfig of
    our own, removed afterwards): the middle mouse button orbits and pans (Blender turns Alt+click
    into a middle click before any tool sees it), the wheel and trackpad zoom; a plain click and X
    are the tool's."""
    import importlib.util
    import os
    from bl_keymap_utils.io import keyconfig_init_from_data
    keys = extension("operators.viewport_keys")
    path = os.path.join(bpy.utils.preset_paths("keyconfig")[0], "keymap_data", "blender_default.py")
    spec = importlib.util.spec_from_file_location("blender_default_keymap", path)
    default = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(default)
    keyconfigs = bpy.context.window_manager.keyconfigs
    keyconfig = keyconfigs.new("Blender default, emulated three-button mouse")
    try:
        keyconfig_init_from_data(keyconfig, default.generate_keymaps(default.Params(use_mouse_emulate_3_button=True)))
        items = keys.navigation_items(keyconfig)
        assert {"view3d.rotate", "view3d.zoom", "view3d.move"} <= {item.idname for item in items}
        for navigation in (event('MIDDLEMOUSE'), event('MIDDLEMOUSE', shift=True), event('WHEELUPMOUSE'),
                           event('WHEELDOWNMOUSE'), event('TRACKPADPAN', 'NOTHING'), event('TRACKPADZOOM', 'NOTHING')):
            assert keys.is_navigation(navigation, items), navigation.type
        assert not keys.is_navigation(event('LEFTMOUSE'), items) and not keys.is_navigation(event('X'), items)
    finally:
        keyconfigs.remove(keyconfig)


@pytest.fixture
def edited(torus):
    """A curve of four control points round the torus' upper outside, and an edit session on it."""
    ring_empties(torus, 4)
    curve = add_curve(samples=17)
    session = extension("operators.edit_tool").EditSession(curve, bpy.context.evaluated_depsgraph_get())
    return curve, session


def test_dragging_a_control_point_moves_it_over_the_surface(torus, edited):
    curve, session = edited
    start = stored_positions(curve)[1]
    index = session.press(*above(start))
    assert index == 1
    target = np.array([-0.2, 1.268, 0.225])
    before = curve_points(curve).copy()
    session.drag(index, *above(target))
    # the curve follows during the drag (in background mode the live update is made at once)
    assert np.linalg.norm(stored_positions(curve)[1][:2] - target[:2]) < 1e-3
    follows = curve_points(curve).copy()
    assert np.abs(follows - before).max() > 0.01
    session.release()
    assert np.abs(curve_points(curve) - follows).max() < 1e-9
    moved = stored_positions(curve)[1]
    surface = evaluated_surface(torus)
    assert surface.closest_points(moved[None])[1][0] < 1e-6
    assert np.linalg.norm(moved[:2] - target[:2]) < 1e-3                     # under the ray straight down
    assert np.abs(curve_points(curve)[0] - stored_positions(curve)[0]).max() < 1e-6
    assert surface.closest_points(curve_points(curve))[1].max() < 1e-6 and curve.manifold_bezier.status == ""


def test_a_click_on_the_curve_inserts_a_point_and_x_deletes_one(torus, edited):
    """A click on the curve away from its control points inserts one there (one curve: between
    the two points whose leg it falls on); X over a control point deletes that one."""
    curve, session = edited
    before = stored_positions(curve).copy()
    middle = curve_points(curve)[8]                          # halfway along the curve
    index = session.press(*above(middle))
    assert index == 2 and len(curve.manifold_bezier.controls) == 5
    assert np.linalg.norm(stored_positions(curve)[2] - middle) < 0.03
    assert np.abs(stored_positions(curve)[[0, 1, 3, 4]] - before).max() < 1e-6
    session.delete(*above(stored_positions(curve)[3]))
    assert len(curve.manifold_bezier.controls) == 4
    assert np.abs(stored_positions(curve)[[0, 1, 3]] - before[[0, 1, 3]]).max() < 1e-6
    assert session.press(*above((0.0, 0.0, 0.5))) == -1                       # a miss changes nothing
    assert len(curve.manifold_bezier.controls) == 4


def test_a_click_on_a_chain_splits_its_segment_there_keeping_the_shape(torus):
    """In a C⁰ chain the click splits the segment under it by de Casteljau subdivision at that
    parameter: the curve keeps its shape, with a new junction where the click was."""
    ring_empties(torus, 7)
    curve = add_curve(samples=17, layout='C0', degree=3)
    session = extension("operators.edit_tool").EditSession(curve, bpy.context.evaluated_depsgraph_get())
    shape = world_curve_points(curve).copy()
    clicked = curve_points(curve)[5]                          # t = 5/16 of the first segment
    assert session.press(*above(clicked)) == 3
    assert len(curve.manifold_bezier.controls) == 10
    assert np.linalg.norm(stored_positions(curve)[3] - clicked) < 1e-5
    surface = evaluated_surface(torus)
    assert surface.closest_points(curve_points(curve))[1].max() < 1e-6
    # the split curve runs where the old one did (on a curved surface, to a small fraction of its size)
    assert distances_to_polyline(world_curve_points(curve), shape).max() < 0.01


def distances_to_polyline(points, polyline):
    """The distance of each point (k, 3) from a polyline (m, 3)."""
    a, b = polyline[:-1], polyline[1:]
    along = np.einsum("kmj,mj->km", points[:, None] - a[None], b - a) / np.einsum("mj,mj->m", b - a, b - a)
    feet = a[None] + np.clip(along, 0.0, 1.0)[..., None] * (b - a)[None]
    return np.linalg.norm(points[:, None] - feet, axis=2).min(axis=1)


def test_esc_puts_the_curve_back_and_the_tool_keeps_the_same_keys(torus, edited, emulated_keymap):
    """Through `handle`: Alt+click navigates, a click and drag moves a point, X deletes; Esc
    (CANCEL) puts the curve back exactly as it was."""
    curve, session = edited
    shape, controls = curve_points(curve).copy(), stored_positions(curve).copy()
    start = controls[1]
    assert session.handle(event('LEFTMOUSE', alt=True), lambda: above(start), emulated_keymap) == 'PASS_THROUGH'
    assert session.dragging == -1
    session.handle(event('LEFTMOUSE'), lambda: above(start), emulated_keymap)
    assert session.dragging == 1
    session.handle(event('MOUSEMOVE', 'NOTHING'), lambda: above((-0.3, 1.25, 0.23)), emulated_keymap)
    session.handle(event('LEFTMOUSE', 'RELEASE'), lambda: above((-0.3, 1.25, 0.23)), emulated_keymap)
    assert np.abs(stored_positions(curve) - controls).max() > 0.03
    session.handle(event('X'), lambda: above(stored_positions(curve)[2]), emulated_keymap)
    assert len(curve.manifold_bezier.controls) == 3
    assert session.handle(event('ESC'), lambda: above(start), emulated_keymap) == 'CANCEL'
    session.cancel()
    assert np.array_equal(curve_points(curve), shape) and np.array_equal(stored_positions(curve), controls)


def test_the_edit_tool_is_offered_for_curves_on_meshes(torus, edited):
    curve, _ = edited
    activate(curve)
    assert bpy.ops.mbezier.edit_on_mesh.poll()
    activate(torus)
    assert not bpy.ops.mbezier.edit_on_mesh.poll()
