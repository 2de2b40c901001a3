"""Manifold Bézier: the de Casteljau algorithm on manifolds, as a Blender extension.

The engine (manifolds/) is plain numpy; operators/ reads and writes Blender data around it and
ui/ holds the settings, panels and preferences.
"""

from . import operators, ui


def register():
    ui.register()
    operators.register()


def unregister():
    operators.unregister()
    ui.unregister()
