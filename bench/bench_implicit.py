"""Curves on implicit surfaces: a 128-sample geodesic cubic on the analytic torus of Fig. 1 and on
a five-element metaball, by the projection variant (Φ_t = proj((1 − t) x + t y), Example 11) and
the intrinsic one (exp integrated on M, log by shooting), against the same cubic on a torus mesh
of about 10^5 triangles by the mesh engine (exact shortest and locally shortest geodesics), in
the same run.

    python bench/bench_implicit.py [--rounds 5] [--triangles 100000]

CPU time (time.process_time) of each curve, the best and the median of --rounds rounds, on one
thread (BLAS and OpenMP pinned to 1 before numpy loads). The mesh's set-up (MeshSurface) is timed
apart. Targets (issue 19): projection under 20 ms, intrinsic under 0.2 s. The table goes to
docs/benchmarks/implicit.md with the machine and the date, and to the terminal.
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
import numpy as np  # noqa: E402

import manifolds as mf  # noqa: E402
from bench import report  # noqa: E402
from manifolds import implicit  # noqa: E402
from manifolds.mesh import MeshSurface  # noqa: E402

MAJOR, MINOR = 1.0, 0.42                                       # Fig. 1's torus
FIG1_ANGLES = ([-160.0, -95.0, -40.0, 25.0], [60.0, 165.0, 0.0, 120.0])
SAMPLES = 128
TARGETS = {"projection": 0.020, "intrinsic": 0.2}

#: Five metaball elements in a bent chain (Blender's defaults: radius 2 scaled, stiffness 2, threshold 0.6).
METABALL = [{"co": (-1.6, 0.0, 0.0), "radius": 1.1, "stiffness": 2.0},
            {"co": (-0.8, 0.5, 0.1), "radius": 1.0, "stiffness": 2.0},
            {"co": (0.0, 0.7, -0.1), "radius": 1.2, "stiffness": 2.0},
            {"co": (0.8, 0.4, 0.2), "radius": 1.0, "stiffness": 2.0},
            {"co": (1.6, -0.1, 0.0), "radius": 1.1, "stiffness": 2.0}]
METABALL_STARTS = [(-2.2, 0.2, 0.5), (-0.6, 1.3, 0.6), (0.6, 1.2, -0.6), (2.2, -0.2, 0.3)]


def torus_point(u, v):
    u, v = np.radians(u), np.radians(v)
    ring = MAJOR + MINOR * np.cos(v)
    return np.stack([ring * np.cos(u), ring * np.sin(u), MINOR * np.sin(v)], axis=-1)


def torus_mesh(triangles):
    """A torus of Fig. 1's radii with about `triangles` triangles (quads split), segments in the
    ratio of the circumferences."""
    quads = triangles // 2
    minor = max(3, int(round(np.sqrt(quads * MINOR / MAJOR))))
    major = max(3, int(round(quads / minor)))
    u, v = np.meshgrid(np.linspace(0, 360, major, endpoint=False), np.linspace(0, 360, minor, endpoint=False),
                       indexing="ij")
    vertices = torus_point(u.ravel(), v.ravel())
    i, j = np.meshgrid(np.arange(major), np.arange(minor), indexing="ij")
    a = i * minor + j
    b = ((i + 1) % major) * minor + j
    c = ((i + 1) % major) * minor + (j + 1) % minor
    d = i * minor + (j + 1) % minor
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return vertices, faces


def cpu_times(function, rounds):
    """CPU seconds of `function()` over `rounds` rounds (after one warm-up call) and its result."""
    result = function()
    times = []
    for _ in range(rounds):
        start = time.process_time()
        result = function()
        times.append(time.process_time() - start)
    return np.array(times), result


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--triangles", type=int, default=100_000)
    args = parser.parse_args(argv)
    t = np.linspace(0.0, 1.0, SAMPLES)

    torus = implicit.surface(implicit.torus(MAJOR, MINOR))
    torus_controls = torus_point(*map(np.array, FIG1_ANGLES))
    metaball = implicit.surface(implicit.metaball(0.6, METABALL))
    metaball_controls = metaball.closest_points(METABALL_STARTS)

    rows, curves = [], {}
    for surface_name, space, controls in (("analytic torus", torus, torus_controls),
                                          ("five-element metaball", metaball, metaball_controls)):
        for variant, phi in (("projection", space.projection), ("intrinsic", space.geodesic)):
            times, curve = cpu_times(lambda: mf.bezier(phi, controls, t), args.rounds)
            curves[(surface_name, variant)] = curve
            on = float(np.max(list(space.conditions(curve))[1][1]) * space.scale)
            rows.append((surface_name, variant, times, f"{on:.1e}", TARGETS[variant]))
        print(f"{surface_name}: done", file=sys.stderr, flush=True)

    vertices, faces = torus_mesh(args.triangles)
    start = time.process_time()
    mesh = MeshSurface(vertices, faces)
    setup = time.process_time() - start
    mesh_controls = mesh.to_surface_points(torus_controls)
    mesh_name = f"torus mesh, {len(faces):,} triangles"
    for variant, phi in (("exact shortest", mesh.geodesic), ("locally shortest", mesh.locally_shortest_geodesic)):
        times, curve = cpu_times(lambda: mf.bezier(phi, mesh_controls, t), args.rounds)
        positions = mesh.positions(curve)
        gap = np.abs(positions - curves[("analytic torus", "intrinsic")]).max()
        rows.append((mesh_name, variant, times, f"{gap:.1e} from the analytic curve", None))
        print(f"{mesh_name} {variant}: done", file=sys.stderr, flush=True)

    anchor = np.min(rows[-2][2])
    intro = (
        f"A {SAMPLES}-sample cubic (Definition 2) through Fig. 1's control points on the torus R = {MAJOR:g}, "
        f"r = {MINOR:g} (u = {FIG1_ANGLES[0]}°, v = {FIG1_ANGLES[1]}°), and through four points of a "
        "five-element metaball (threshold 0.6, stiffness 2). CPU time of one curve, best and median of "
        f"{args.rounds} rounds after a warm-up; the mesh's set-up ({setup:.2f} s for {len(faces):,} triangles) "
        "is not in its rows. The last column: the largest |h| / |∇h| of the curve's points (their distance "
        "to the surface), or for the mesh the largest distance from the analytic torus's intrinsic curve "
        "(the mesh's own approximation of the torus).")
    lines = [
        "| surface | Φ | best (ms) | median (ms) | target | vs exact shortest on the mesh | check |",
        "|---|---|---:|---:|---|---:|---|",
    ]
    for surface_name, variant, times, check, target in rows:
        best, median = 1000 * times.min(), 1000 * np.median(times)
        goal = "—" if target is None else (f"< {1000 * target:g} ms: " + ("met" if times.min() < target else "missed"))
        lines.append(f"| {surface_name} | {variant} | {best:.1f} | {median:.1f} | {goal} | "
                     f"{times.min() / anchor:.3f}× | {check} |")
    print("wrote", report.write_page("implicit", "Curves on implicit surfaces: speed", __file__, intro, lines,
                                     "one thread", "Reproduce: `python bench/bench_implicit.py` (a few minutes, "
                                     "most of it the metaball's intrinsic curve); `--rounds`, `--triangles`."))


if __name__ == "__main__":
    main()
