"""Manifold Bézier: the de Casteljau algorithm on manifolds, as a Blender extension.

The engine (manifolds/) is plain numpy; operators/ reads and writes Blender data around it and
ui/ holds the settings, panels and preferences; figures/ builds the paper's figures and cli.py is
the command line (`blender -c manifold_bezier ...`).
"""

from . import cli, operators, ui


def register():
    ui.register()
    operators.register()
    cli.register()


def unregister():
    cli.unregister()
    operators.unregister()
    ui.unregister()
