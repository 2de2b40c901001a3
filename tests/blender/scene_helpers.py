"""Scene set-up shared by the Blender tests."""

import bpy


def add_empties(positions, names=None, scales=None):
    """Empties at `positions`, linked and selected (names default to Empty.000, …)."""
    empties = []
    for i, position in enumerate(positions):
        empty = bpy.data.objects.new(names[i] if names else f"Empty.{i:03d}", None)
        empty.location = position
        if scales is not None:
            empty.scale = (scales[i],) * 3
        bpy.context.collection.objects.link(empty)
        empty.select_set(True)
        empties.append(empty)
    bpy.context.view_layer.update()
    return empties
