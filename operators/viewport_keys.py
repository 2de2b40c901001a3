"""Events the viewport tools (draw, edit) leave to Blender: every navigation of the user's own
keymap (the middle mouse button, Alt with an emulated three-button mouse, trackpad gestures, the
wheel, NDOF devices), matched against its keymap items rather than a fixed list of keys."""

import bpy

#: The 3D View operators that navigate rather than edit.
NAVIGATION_OPERATORS = frozenset({
    "view3d.rotate", "view3d.move", "view3d.zoom", "view3d.dolly", "view3d.view_pan", "view3d.view_orbit",
    "view3d.view_roll", "view3d.zoom_border", "view3d.view_all", "view3d.view_selected", "view3d.view_center_cursor",
    "view3d.view_center_pick", "view3d.view_axis", "view3d.view_persportho", "view3d.view_camera",
    "view3d.navigate", "view3d.fly", "view3d.walk", "view3d.smoothview", "view3d.localview",
})
#: Keymaps that hold them.
KEYMAPS = ("3D View", "3D View Generic", "View3D Walk Modal", "View3D Fly Modal")
#: Passed through when the keymap has no navigation at all (background mode loads no keymaps).
FALLBACK = frozenset({'MIDDLEMOUSE', 'WHEELUPMOUSE', 'WHEELDOWNMOUSE', 'TRACKPADPAN', 'TRACKPADZOOM',
                      'MOUSEROTATE', 'MOUSESMARTZOOM'})


def navigation_items(keyconfig=None):
    """The active navigation items of a keyconfig (default: the user's, which has their
    preferences in it, such as Emulate 3 Button Mouse)."""
    if keyconfig is None:
        keyconfig = bpy.context.window_manager.keyconfigs.user
    items = []
    for name in KEYMAPS:
        keymap = keyconfig.keymaps.get(name) if keyconfig is not None else None
        if keymap is not None:
            items.extend(item for item in keymap.keymap_items
                         if item.active and (item.idname in NAVIGATION_OPERATORS or item.idname.startswith("view3d.ndof")))
    return items


def _modifier_matches(wanted, held):
    return wanted == -1 or bool(wanted) == bool(held)


#: Keymap types that stand for several event types (the wheel "in" and "out" are up or down as
#: the preferences' zoom direction says).
ALIASES = {'WHEELINMOUSE': {'WHEELUPMOUSE', 'WHEELDOWNMOUSE'}, 'WHEELOUTMOUSE': {'WHEELUPMOUSE', 'WHEELDOWNMOUSE'}}


def matches(item, event):
    """Whether a keymap item would take this event: its key, its value (a drag or click item
    starts with the press) and its modifier keys."""
    if event.type != item.type and event.type not in ALIASES.get(item.type, ()):
        return False
    if item.value not in {'ANY', event.value} and not (event.value == 'PRESS' and item.value in {'CLICK_DRAG', 'CLICK'}):
        return False
    if item.any:
        return True
    return all(_modifier_matches(getattr(item, key), getattr(event, key, False))
               for key in ("shift", "ctrl", "alt", "oskey"))


def is_navigation(event, items=None):
    """Whether the event navigates the view in the user's keymap (NDOF events always do)."""
    items = navigation_items() if items is None else items
    if event.type.startswith("NDOF"):
        return True
    if not items:
        return event.type in FALLBACK
    return any(matches(item, event) for item in items)
