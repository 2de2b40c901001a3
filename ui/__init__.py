"""Panels, property groups and preferences."""

from . import panels, preferences, properties

_parts = (properties, preferences, panels)


def register():
    for part in _parts:
        part.register()


def unregister():
    for part in reversed(_parts):
        part.unregister()
