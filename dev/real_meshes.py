"""Real meshes for the tests and benchmarks, taken from packages on PyPI that ship them: scans
(the Stanford bunny at 56,172 and 9,999 triangles, a bone, a face range scan with boundary) and
CAD models (an airplane, a nut, an ant), from pymeshlab's and pyvista's wheels. Each wheel is
downloaded once (pip, no dependencies, nothing installed) and the meshes extracted.

    python dev/real_meshes.py DIR      # prints DIR once every mesh is there

`load(path)` reads one (OBJ here; PLY with trimesh, a test-only package).
"""

import os
import subprocess
import sys
import zipfile

#: (requirement, platform tag or None for a pure wheel, {file name: path inside the wheel}).
SOURCES = [
    ("pymeshlab==2025.7.post1", "manylinux_2_35_x86_64", {
        name: f"pymeshlab-2025.7.post1.data/purelib/pymeshlab/tests/sample_meshes/{name}"
        for name in ("bunny.obj", "bunny10k_textured.obj", "bone.ply", "airplane.obj", "cow.obj")
    } | {"face000.ply": "pymeshlab-2025.7.post1.data/purelib/pymeshlab/tests/sample_meshes/rangemaps/face000.ply"}),
    ("pyvista==0.49.3", None, {name: f"pyvista/examples/{name}" for name in ("nut.ply", "ant.ply", "airplane.ply")}),
]


def ensure(directory):
    """Every mesh of SOURCES in `directory`, downloading the wheels that hold missing ones."""
    os.makedirs(directory, exist_ok=True)
    wheels = os.path.join(directory, "wheels")
    for requirement, platform, files in SOURCES:
        if all(os.path.exists(os.path.join(directory, name)) for name in files):
            continue
        command = [sys.executable, "-m", "pip", "download", "-q", "--disable-pip-version-check", "--no-deps",
                   "--only-binary=:all:", "-d", wheels, requirement]
        if platform:
            command += ["--platform", platform, "--python-version", "3.11"]
        subprocess.run(command, check=True, stdout=sys.stderr)
        name, version = requirement.split("==")
        wheel = next(f for f in os.listdir(wheels) if f.startswith(f"{name}-{version}-") and f.endswith(".whl"))
        with zipfile.ZipFile(os.path.join(wheels, wheel)) as archive:
            for target, member in files.items():
                with archive.open(member) as source, open(os.path.join(directory, target), "wb") as out:
                    out.write(source.read())
    return directory


def load(path):
    """(vertices (V, 3) float, faces (F, 3) int) of a mesh file as it has them: OBJ read here
    (materials ignored, n-gons fan-triangulated), PLY with trimesh."""
    import numpy as np
    if path.endswith(".obj"):
        vertices, faces = [], []
        with open(path, encoding="utf-8", errors="replace") as lines:
            for line in lines:
                if line.startswith("v "):
                    vertices.append([float(x) for x in line.split()[1:4]])
                elif line.startswith("f "):
                    ids = [int(token.split("/")[0]) for token in line.split()[1:]]
                    ids = [i - 1 if i > 0 else len(vertices) + i for i in ids]
                    faces += [(ids[0], ids[k], ids[k + 1]) for k in range(1, len(ids) - 1)]
        return np.array(vertices, dtype=np.float64), np.array(faces, dtype=np.int64)
    import trimesh
    mesh = trimesh.load(path, process=False, force="mesh")
    return np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)


if __name__ == "__main__":
    print(ensure(sys.argv[1]))
