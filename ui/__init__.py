"""Panels, property groups, preferences, menus and the viewport overlay."""

from . import drawing_properties, menus, motion_properties, overlay, panels, preferences, properties, tensor_properties

_parts = (properties, motion_properties, tensor_properties, drawing_properties, preferences, panels, menus, overlay)


def register():
    for part in _parts:
        part.register()


def unregister():
    for part in reversed(_parts):
        part.unregister()
