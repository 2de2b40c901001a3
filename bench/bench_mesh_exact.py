"""Shortest paths between nearby points against exact distances and potpourri3d's edge flips.

On the benchmark's noisy sculpt-like spheres (and its icospheres), seeded pairs of vertices 0.05
to 0.3 apart (up to about a tenth of the sphere's size), each searched from scratch, are compared
with pygeodesic's exact (MMP) distance and with potpourri3d's EdgeFlipGeodesicSolver (a locally
shortest path from its edge path), in the same run.

    python bench/bench_mesh_exact.py [--levels 5 6 7] [--pairs 40] [--kinds sculpt icosphere]

The sculpt alone by default: on the smooth icosphere the oracle itself is slow from 3.3 × 10^5
triangles (40 pairs took over 20 minutes there).

Columns: the seconds of all the searches (ours, then potpourri3d's) and their ratio; for each
method, how many of the pairs come within 1e-6 relative of the exact distance, and the worst
length ÷ exact. The exact distances are not timed (MMP takes seconds per pair on 10^6 triangles).
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import numpy as np  # noqa: E402

from bench.bench_mesh import icosphere, polyline_length, sculpt  # noqa: E402
from manifolds.mesh import MeshSurface  # noqa: E402

#: Relative excess over the exact distance that still counts as exact.
EXACT = 1e-6


def nearby_pairs(vertices, count, rng):
    """`count` vertex pairs (start, end), each end the vertex whose distance from its start is
    nearest to a uniform draw from [0.05, 0.3]."""
    pairs = []
    for _ in range(count):
        start = int(rng.integers(len(vertices)))
        offsets = np.linalg.norm(vertices - vertices[start], axis=1)
        end = int(np.argmin(np.abs(offsets - rng.uniform(0.05, 0.3))))
        if end != start:
            pairs.append((start, end))
    return pairs


def timed(function):
    start = time.perf_counter()
    result = function()
    return result, time.perf_counter() - start


def compare(mesh, pairs, exact, reference):
    """(our seconds, potpourri3d's seconds, our lengths ÷ exact, potpourri3d's ÷ exact)."""
    ours, theirs, own_ratio, their_ratio = 0.0, 0.0, [], []
    for start, end in pairs:
        distance, _ = exact.geodesicDistance(start, end)
        ends = mesh.at_vertices(np.array([start, end]))
        path, seconds = timed(lambda: mesh.shortest_paths.path(ends[0], ends[1]))
        ours += seconds
        points, seconds = timed(lambda: reference.find_geodesic_path(start, end))
        theirs += seconds
        own_ratio.append(path.length / distance)
        their_ratio.append(polyline_length(points) / distance)
    return ours, theirs, np.array(own_ratio), np.array(their_ratio)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[5, 6, 7])
    parser.add_argument("--pairs", type=int, default=40)
    parser.add_argument("--kinds", nargs="+", choices=("sculpt", "icosphere"), default=["sculpt"])
    args = parser.parse_args(argv)
    import potpourri3d as pp3d
    import pygeodesic.geodesic as pygeodesic

    print("| mesh | pairs | seconds | potpourri3d seconds | time ÷ potpourri3d | exact to 1e-6 | worst ÷ exact "
          "| potpourri3d exact to 1e-6 | potpourri3d worst ÷ exact |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for level in args.levels:
        base_vertices, faces = icosphere(level)
        for kind in args.kinds:
            vertices = sculpt(base_vertices) if kind == "sculpt" else base_vertices
            mesh = MeshSurface(vertices, triangles=faces)
            mesh.shortest_paths                               # set up outside the timing
            # both oracles take the mesh as the engine holds it, so vertex ids agree
            exact = pygeodesic.PyGeodesicAlgorithmExact(mesh.vertices, mesh.triangles)
            reference = pp3d.EdgeFlipGeodesicSolver(mesh.vertices, mesh.triangles)
            pairs = nearby_pairs(mesh.vertices, args.pairs, np.random.default_rng(level))
            ours, theirs, own, their = compare(mesh, pairs, exact, reference)
            print(f"| {kind} {len(faces):,} tris | {len(pairs)} | {ours:.3g} | {theirs:.3g} | {ours / theirs:.1f} "
                  f"| {np.sum(own <= 1 + EXACT)} | {own.max():.6f} | {np.sum(their <= 1 + EXACT)} "
                  f"| {their.max():.6f} |", flush=True)


if __name__ == "__main__":
    main()
