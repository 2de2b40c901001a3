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


def evaluated_surface(obj, world=False):
    """An independent MeshSurface of an object's evaluated mesh (its loop triangles), read here, not
    by the extension; with `world`, as it stands in the world (its matrix applied to every vertex)."""
    import numpy as np
    from manifolds.mesh import MeshSurface
    evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    mesh.calc_loop_triangles()
    vertices = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", vertices)
    triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    evaluated.to_mesh_clear()
    vertices = vertices.reshape(-1, 3)
    return MeshSurface(in_world(obj, vertices) if world else vertices, triangles=triangles.reshape(-1, 3))


def world_surface(obj):
    """evaluated_surface as the mesh stands in the world."""
    return evaluated_surface(obj, world=True)


def in_world(obj, points):
    """Points (k, 3) given in an object's space, in world space."""
    import numpy as np
    matrix = np.array(obj.matrix_world)
    return np.asarray(points, dtype=np.float64) @ matrix[:3, :3].T + matrix[:3, 3]


def world_curve_points(obj):
    """The world positions of a curve object's first spline."""
    import numpy as np
    spline = obj.data.splines[0]
    flat = np.empty(len(spline.points) * 4)
    spline.points.foreach_get("co", flat)
    return in_world(obj, flat.reshape(-1, 4)[:, :3])
