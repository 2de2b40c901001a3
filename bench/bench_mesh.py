"""Mesh geodesics: set-up, single shortest paths, an exp trace and 128-sample cubic curves (their
control points a tenth of the size apart, and scattered round a point as in earlier tables) on
icospheres and a noisy sculpt-like sphere from 10^4 to 10^6 triangles, against potpourri3d's
EdgeFlipGeodesicSolver on the same vertex pairs in the same run.

    python bench/bench_mesh.py [--levels 5 6 8] [--skip-far-above 400000]

Times are wall-clock seconds on one thread, measured without tracing; memory is the peak of Python
allocations (tracemalloc, which numpy reports to) in a second, traced run of the operation, left
out (—) for operations over 20 s.
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import numpy as np  # noqa: E402

import manifolds as mf  # noqa: E402
from bench import report  # noqa: E402
from manifolds.mesh import MeshSurface  # noqa: E402


def icosphere(level):
    """Vectorised icosphere: 20 · 4^level triangles on the unit sphere."""
    t = (1 + 5 ** 0.5) / 2
    vertices = np.array([(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
                         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)], float)
    faces = np.array([(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
                      (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
                      (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)])
    vertices /= np.linalg.norm(vertices, axis=1, keepdims=True)
    for _ in range(level):
        edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        middle = vertices[unique].sum(axis=1)
        middle /= np.linalg.norm(middle, axis=1, keepdims=True)
        ids = len(vertices) + inverse.reshape(3, -1).T           # ab, bc, ca per face
        vertices = np.concatenate([vertices, middle])
        a, b, c = faces.T
        ab, bc, ca = ids.T
        faces = np.concatenate([np.stack(x, 1) for x in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    return vertices, faces


def sculpt(vertices, seed=5):
    """Low-frequency bumps and fine noise along the normals: a sculpt-like surface."""
    rng = np.random.default_rng(seed)
    height = np.zeros(len(vertices))
    for centre in rng.normal(size=(12, 3)):
        centre /= np.linalg.norm(centre)
        height += 0.08 * rng.uniform(-1, 1) * np.exp(-np.sum((vertices - centre) ** 2, axis=1) / 0.05)
    height += 0.002 * rng.normal(size=len(vertices))
    return vertices * (1 + height)[:, None]


def measure(function, memory=True):
    """(result, seconds, peak MiB or None): timed untraced, then traced once for memory."""
    start = time.perf_counter()
    result = function()
    seconds = time.perf_counter() - start
    peak = None
    if memory and seconds < 20:
        tracemalloc.start()
        function()
        peak = tracemalloc.get_traced_memory()[1] / 2 ** 20
        tracemalloc.stop()
    return result, seconds, peak


def control_polygon(mesh, start, rng, step=0.2):
    """Four control points (surface points) from `start`, each `step` (a tenth of the unit
    sphere's size) from the one before, the polygon turning by up to 60° at each: steps along the
    sphere's tangent plane, each end projected onto the mesh."""
    points = [start]
    heading = rng.normal(size=3)
    for _ in range(3):
        radial = points[-1] / np.linalg.norm(points[-1])
        heading -= (heading @ radial) * radial
        heading /= np.linalg.norm(heading)
        points.append(mesh.positions(mesh.closest_points(points[-1] + step * heading)[0][0]))
        angle = rng.uniform(-np.pi / 3, np.pi / 3)
        heading = np.cos(angle) * heading + np.sin(angle) * np.cross(radial, heading)
    return mesh.closest_points(np.array(points))[0]


def polyline_length(points):
    return float(np.sum(np.linalg.norm(np.diff(points, axis=0), axis=1)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[5, 6, 8])
    parser.add_argument("--skip-far-above", type=int, default=400_000,
                        help="skip far pairs and curves on meshes with more triangles than this")
    args = parser.parse_args(argv)
    try:
        import potpourri3d as pp3d
    except ImportError:
        pp3d = None
    rows = []

    def row(mesh_name, what, seconds, memory, ratio="", length_ratio=""):
        shown = "—" if memory is None else f"{memory:.0f}"
        rows.append(f"| {mesh_name} | {what} | {seconds:.3g} | {shown} | {ratio} | {length_ratio} |")
        print(rows[-1], flush=True)

    rows.extend(["| mesh | operation | seconds | peak MiB | time ÷ potpourri3d | length ÷ potpourri3d |",
                 "|---|---|---:|---:|---:|---:|"])
    print("\n".join(rows))
    for level in args.levels:
        base_vertices, faces = icosphere(level)
        for kind, vertices in (("icosphere", base_vertices), ("sculpt", sculpt(base_vertices))):
            name = f"{kind} {len(faces):,} tris"
            mesh, seconds, memory = measure(lambda: MeshSurface(vertices, triangles=faces))
            # what shortest paths need; the closest-point grid is built on the first query of
            # many points (a few are answered without it), as potpourri3d builds no such index
            _, more, _ = measure(lambda: mesh.shortest_paths, memory=False)
            reference = None
            if pp3d is not None:
                reference, ref_seconds, _ = measure(lambda: pp3d.EdgeFlipGeodesicSolver(vertices, faces), memory=False)
            ratio = f"{(seconds + more) / ref_seconds:.2f}" if reference is not None else ""
            row(name, "set-up", seconds + more, memory, ratio)
            rng = np.random.default_rng(level)
            start_vertex = int(rng.integers(len(vertices)))
            offsets = np.linalg.norm(vertices - vertices[start_vertex], axis=1)
            near_vertex = int(np.argmin(np.abs(offsets - 0.2)))   # a tenth of the size (2)
            far_vertex = int(np.argmax(offsets))
            pairs = [("near", near_vertex)]
            if len(faces) <= args.skip_far_above:
                pairs.append(("far", far_vertex))
            for label, end_vertex in pairs:
                ends = mesh.at_vertices(np.array([start_vertex, end_vertex]))
                path, seconds, memory = measure(lambda: mesh.path(ends[0], ends[1]))
                ratio = length_ratio = ""
                if reference is not None:
                    ref_path, ref_seconds, _ = measure(lambda: reference.find_geodesic_path(start_vertex, end_vertex),
                                                       memory=False)
                    ratio = f"{seconds / ref_seconds:.1f}"
                    length_ratio = f"{path.length / polyline_length(ref_path):.6f}"
                row(name, f"shortest path, {label} pair", seconds, memory, ratio, length_ratio)
            start = mesh.at_vertices(np.array([start_vertex]))[0]
            tangent = mesh.log(start, mesh.at_vertices(np.array([near_vertex]))[0])
            _, seconds, memory = measure(lambda: mesh.exp(start, tangent))
            row(name, "exp trace (length 0.2)", seconds, memory)
            # the cubic: control points a tenth of the size apart; and, as in the tables
            # before, points scattered round the start (its legs 0.16 to 0.65 on the icosphere)
            scattered = vertices[start_vertex] + 0.2 * rng.normal(size=(4, 3))
            for label, controls in (("", control_polygon(mesh, vertices[start_vertex], rng)),
                                    (", scattered controls", mesh.closest_points(scattered)[0])):
                t = np.linspace(0, 1, 128)
                # each curve starts with no remembered paths (in both the timed and the traced run)
                _, seconds, memory = measure(lambda: (mesh.forget_paths(),
                                                      mf.bezier(mesh.geodesic, controls, t)))
                row(name, f"cubic, 128 samples, direct{label}", seconds, memory)
                _, seconds, memory = measure(lambda: (mesh.forget_paths(),
                                                      mf.trace_by_subdivision(mesh.geodesic, controls, 7)))
                row(name, f"cubic, 129 points, subdivision{label}", seconds, memory)
    print("wrote", report.write_page("mesh-sizes", "Mesh geodesics on generated meshes of growing size", __file__,
                                     __doc__.split("\n\n", 1)[1], rows, "one thread"))


if __name__ == "__main__":
    main()
