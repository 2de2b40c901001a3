"""Panels, property groups, preferences, menus and the viewport overlay."""

from . import menus, overlay, panels, preferences, properties

_parts = (properties, preferences, panels, menus, overlay)


def register():
    for part in _parts:
        part.register()


def unregister():
    for part in reversed(_parts):
        part.unregister()
