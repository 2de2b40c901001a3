"""Cutting a curve into a mesh and geodesic bands round it, on sculpt-like meshes up to 1.3 million
triangles, against named anchors in the same run.

    python bench/bench_cutting.py [--levels 6 7 8] [--rounds 3]

Mesh: the rough sculpt-like sphere of bench/bench_mesh.py (icosphere level 6, 7, 8: 81,920 to
1,310,720 triangles, unit size). Curve: a cubic Bézier through four control points a tenth of
the mesh apart, 128 samples (shortest geodesics, Direct evaluation; made before timing). Timed,
in CPU seconds (process time), the median of the rounds, on a surface set up with its exact-search
tables and path graph (as the curve's own surface is when the operators run):

- cut: the curve traced through the triangles and cut into the mesh (manifolds/mesh/cut.py), as
  Cut Curve into Mesh runs it; anchor: trimesh's mesh_plane, the section of the same mesh by a
  plane through the curve's middle (numpy, the whole mesh; the segments only, no new mesh), the
  ratio ours ÷ its;
- band: the exact distance from the continuous curve (its nodes and straight pieces) to every
  vertex within 5% of the mesh's size, as Geodesic Band runs it; anchor: potpourri3d's heat
  method from the vertices nearest the curve's points over the whole mesh (its factorisation made
  before timing), the ratio ours ÷ its;
- groove: the level lines of a V groove 1% of the mesh's size wide found and cut in with the curve
  (manifolds/mesh/grooves.py and the cut), as Cut Curve into Mesh runs it with a groove (the
  sinking, a few numpy operations, left out); no outside anchor does this: the ratio is to our
  own cut of the curve alone.

The table goes to docs/benchmarks/cutting.md with the machine and date.
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
import numpy as np  # noqa: E402

from bench import report  # noqa: E402
from bench.bench_mesh import control_polygon, icosphere, sculpt  # noqa: E402
from manifolds.mesh import MeshSurface, curves  # noqa: E402
from manifolds.mesh.bands import distances  # noqa: E402
from manifolds.mesh.cut import cut  # noqa: E402
from manifolds.mesh.grooves import level_lines  # noqa: E402
from manifolds.mesh.polygons import Polygons  # noqa: E402
from manifolds.mesh.tracks import trace  # noqa: E402

BAND = 0.05
GROOVE = 0.01


def cpu(function):
    start = time.process_time()
    result = function()
    return result, time.process_time() - start


def groove(polygons, surface, samples, width):
    """A cut with a V groove, as the operator makes it (the sinking left out)."""
    tracks = [trace(surface, samples)]
    return cut(polygons, surface, tracks, guides=level_lines(polygons, surface, tracks, width)[0])


def run(level, rounds):
    vertices, faces = icosphere(level)
    vertices = sculpt(vertices)
    polygons = Polygons.from_faces(vertices, faces)
    mesh = MeshSurface(vertices, faces)
    rng = np.random.default_rng(level)
    start = mesh.closest_points(vertices[rng.integers(len(vertices))][None])[0][0]
    controls = control_polygon(mesh, mesh.positions(start), rng)
    _, samples, _ = curves.evaluate_curve(mesh, controls, "SHORTEST", samples=128)
    import potpourri3d
    import trimesh
    heat = potpourri3d.MeshHeatMethodDistanceSolver(vertices, faces)
    solid = trimesh.Trimesh(vertices, faces, process=False)
    radius = BAND * mesh.scale
    nearest = np.unique(mesh.triangles[samples[:, 0].astype(int), np.argmax(samples[:, 1:], axis=1)])
    heat.compute_distance_multisource(nearest)                         # its factorisation, before timing
    normal = np.cross(*(mesh.positions(samples[[0, -1]]) - mesh.positions(samples[64])))
    times = {"cut": [], "slice": [], "band": [], "heat": [], "groove": []}
    for _ in range(rounds):
        fresh = MeshSurface(vertices, faces)
        fresh.exact_geodesics.tables()
        fresh.shortest_paths                                          # the path graph: set-up too
        result, seconds = cpu(lambda: cut(polygons, fresh, trace(fresh, samples)))
        times["cut"].append(seconds)
        times["slice"].append(cpu(lambda: trimesh.intersections.mesh_plane(
            solid, normal, mesh.positions(samples[64])))[1])
        band, seconds = cpu(lambda: distances(fresh, samples, radius))
        times["band"].append(seconds)
        times["heat"].append(cpu(lambda: heat.compute_distance_multisource(nearest))[1])
        times["groove"].append(cpu(lambda: groove(polygons, fresh, samples, GROOVE * mesh.scale))[1])
    median = {k: statistics.median(v) for k, v in times.items()}
    ratio = lambda a, b: statistics.median([x / y for x, y in zip(times[a], times[b])])
    return {"triangles": len(faces), "new vertices": len(result.vertex_edge), "edges": len(result.edges),
            "band vertices": len(band[0]), **median, "cut ratio": ratio("cut", "slice"),
            "band ratio": ratio("band", "heat"), "groove ratio": ratio("groove", "cut")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[6, 7, 8])
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args(argv)
    rows = []
    for level in args.levels:
        row = run(level, args.rounds)
        rows.append(row)
        print(row, flush=True)
    lines = ["| triangles | cut (s) | new vertices / edges | ÷ trimesh plane section | band 5% (s) | band vertices "
             "| ÷ potpourri3d heat method | groove 1% (s) | ÷ our cut |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['triangles']:,} | {r['cut']:.3f} | {r['new vertices']} / {r['edges']} "
                     f"| {r['cut ratio']:.2f} | {r['band']:.3f} | {r['band vertices']:,} | {r['band ratio']:.2f} "
                     f"| {r['groove']:.3f} | {r['groove ratio']:.2f} |")
    intro = __doc__.split("\n\n", 2)[2].split("\n\nThe table")[0] + f"\n\nMedian of {args.rounds} rounds, CPU seconds."
    print("wrote", report.write_page("cutting", "Cutting and bands: benchmark", __file__, intro, lines, "one thread"))


if __name__ == "__main__":
    main()
