"""Write tests/data/suzanne.npz: Blender's Suzanne, subdivided once (Catmull-Clark) and
triangulated, for the mesh-geodesic tests that run without Blender. Run with a bpy Python:

    .venvs/bpy-5.0.1/bin/python dev/make_test_meshes.py
"""

import os

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.mesh.primitive_monkey_add()
    obj = bpy.context.active_object
    modifier = obj.modifiers.new("subdivide", 'SUBSURF')
    modifier.levels = 1
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    mesh.calc_loop_triangles()
    vertices = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", vertices)
    triangles = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    path = os.path.join(HERE, "..", "tests", "data", "suzanne.npz")
    np.savez_compressed(path, vertices=vertices.reshape(-1, 3), triangles=triangles.reshape(-1, 3))
    print(f"wrote {path}: {len(mesh.vertices)} vertices, {len(mesh.loop_triangles)} triangles")


if __name__ == "__main__":
    main()
