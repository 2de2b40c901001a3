"""Engine speed: cubic and degree-7 Bézier curves on every space at 10^5 and 10^6 parameters,
vectorised, against a plain per-point Python loop over the same Φ in the same run.

    python bench/bench_engine.py [--sizes 100000 1000000] [--loop-points 2000] [--only SPACE]

Writes docs/benchmarks/engine.md (not with --only).

One core: BLAS and OpenMP threads are pinned to 1 before numpy loads. The loop runs the triangle of
Definition 2 one parameter at a time, calling the same basic function on single points; its rate
is measured on --loop-points parameters (it is too slow to run 10^6 of them).
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import numpy as np  # noqa: E402

import manifolds as mf  # noqa: E402
from bench import report  # noqa: E402


def near(space, rng, count, spread):
    base = space.random(rng)
    base = np.broadcast_to(base, (count,) + space.point_shape)
    return space.exp(base, space.random_tangent(rng, base, spread))


def cases(rng):
    s2, so3, se3, spd = mf.Sphere(2), mf.Rotations(), mf.RigidMotions(), mf.SPD(3)
    product = mf.RigidMotions("product")
    canal = mf.Product(mf.Euclidean(3), mf.PositiveReals(), mf.Sphere(2))
    gl = mf.InvertibleMatrices(3)
    return [
        ("R^3", "linear", mf.bezier, mf.Euclidean(3).geodesic, 0.8),
        ("S^2", "geodesic", mf.bezier, s2.geodesic, 0.5),
        ("S^2", "tangent projection", mf.bezier, s2.tangent_projection, 0.3),
        ("S^2", "stereographic", mf.bezier, s2.stereographic_segment, 0.3),
        ("SO(3)", "geodesic", mf.bezier, so3.geodesic, 0.5),
        ("SO(3)", "Cayley", mf.bezier, so3.cayley, 0.5),
        ("SE(3)", "geodesic", mf.bezier, se3.geodesic, 0.5),
        ("SE(3)", "Cayley", mf.bezier, se3.cayley, 0.5),
        ("SE(3)", "projected Bézier", lambda phi, p, t: se3.projected_bezier(p, t), se3.geodesic, 0.5),
        ("SO(3)×R^3", "geodesic", mf.bezier, product.geodesic, 0.5),
        ("SPD(3)", "geodesic", mf.bezier, spd.geodesic, 0.5),
        ("GL(3)", "rational", mf.bezier, gl.rational, 0.0),
        ("R+", "geodesic", mf.bezier, mf.PositiveReals().geodesic, 0.8),
        ("R^3×R+×S^2", "geodesic", mf.bezier, canal.geodesic, 0.5),
    ]


def loop_point(phi, controls, t):
    """Definition 2 for one parameter, one Φ call per pair: the plain Python baseline."""
    level = list(controls)
    for _ in range(len(controls) - 1):
        level = [phi(level[i], level[i + 1], t) for i in range(len(level) - 1)]
    return level[0]


def loop_projected(space, controls, t):
    n = len(controls) - 1
    weights = mf.bernstein_basis(n, t)[0]
    return space.closest_point(sum(w * p for w, p in zip(weights, controls)))


def best_time(function, repeats):
    best = np.inf
    for _ in range(repeats):
        start = time.process_time()   # CPU time: other jobs on the machine do not count
        function()
        best = min(best, time.process_time() - start)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", nargs="+", type=int, default=[100_000, 1_000_000])
    parser.add_argument("--degrees", nargs="+", type=int, default=[3, 7])
    parser.add_argument("--loop-points", type=int, default=2000)
    parser.add_argument("--only", help="only spaces whose name contains this")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(7)
    rows = ["| space | Φ | degree | points | vectorised (points/s) | loop (points/s) | ratio |",
            "|---|---|---:|---:|---:|---:|---:|"]
    print("\n".join(rows))
    for space_name, phi_name, evaluate, phi, spread in cases(rng):
        if args.only and args.only not in space_name:
            continue
        for degree in args.degrees:
            space = phi.space
            if isinstance(space, mf.InvertibleMatrices):
                controls = np.eye(3) + 0.2 * rng.normal(size=(degree + 1, 3, 3))
            else:
                controls = near(space, rng, degree + 1, spread)
            sample = np.sort(rng.uniform(0, 1, args.loop_points))
            if phi_name == "projected Bézier":
                loop = best_time(lambda: [loop_projected(space, controls, np.array([t])) for t in sample], 1)
            else:
                loop = best_time(lambda: [loop_point(phi, controls, t) for t in sample], 1)
            loop_rate = args.loop_points / loop
            for size in args.sizes:
                t = np.linspace(0, 1, size)
                seconds = best_time(lambda: evaluate(phi, controls, t), 2 if size <= 100_000 else 1)
                rate = size / seconds
                rows.append(f"| {space_name} | {phi_name} | {degree} | {size:.0e} | {rate:,.0f} | "
                            f"{loop_rate:,.0f} | {rate / loop_rate:,.0f}× |")
                print(rows[-1], flush=True)
    if not args.only:
        print("wrote", report.write_page("engine", "The engine on closed-form spaces", __file__,
                                         __doc__.rsplit("\n\n", 1)[1], rows, "one thread"))


if __name__ == "__main__":
    main()
