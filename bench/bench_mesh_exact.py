"""Mesh geodesics against potpourri3d's edge-flip solver, in the same run: set-up, exact shortest
paths between nearby and far vertex pairs, locally shortest paths, and 128-sample cubics; with
how many paths of each method are exact (against pygeodesic's MMP).

    python bench/bench_mesh_exact.py [--meshes bunny bunny16 bunny64 sculpt] [--rounds 3] [--out FILE]

Meshes: the Stanford bunny scan of 56,172 triangles (pymeshlab's, fetched by dev/real_meshes.py),
the same surface subdivided at its edges' midpoints to 898,752 and 3,595,008 triangles (the same
polyhedron, so the same geodesics), and the rough sculpt-like sphere of bench/bench_mesh.py at
1,310,720 triangles. Times are CPU seconds (process time) summed over the pairs; each ratio is
ours ÷ potpourri3d's over the same pairs in the same round, the median of the rounds. potpourri3d
returns one locally shortest path (an edge path straightened by flips). The exactness columns
count the pairs within 1e-6 relative of MMP's distance, measured on the part of the mesh that
meets the ellipsoid |x − a| + |x − b| ≤ L of our exact length (every shorter path lies there).
Set-up memory is the resident memory a fresh process holds after setting up (the solver alive),
less what it held with the mesh loaded. The table goes to docs/benchmarks/mesh.md with the machine and date.
"""

import os

for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_name] = "1"

import argparse  # noqa: E402
import datetime  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
sys.path.insert(0, os.path.join(REPO, "dev"))
import numpy as np  # noqa: E402

import manifolds as mf  # noqa: E402
import real_meshes  # noqa: E402
from bench.bench_mesh import icosphere, polyline_length, sculpt  # noqa: E402
from manifolds.mesh import MeshSurface  # noqa: E402

EXACT = 1e-6
MESHES = os.environ.get("MANIFOLD_BEZIER_MESHES") or os.path.join(REPO, ".venvs", "meshes")


def midpoint_subdivided(vertices, faces, times):
    """Each triangle split in four at its edges' midpoints, `times` over: the same polyhedron."""
    for _ in range(times):
        edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
        unique, inverse = np.unique(edges, axis=0, return_inverse=True)
        middle = len(vertices) + inverse.reshape(3, -1).T
        vertices = np.concatenate([vertices, vertices[unique].mean(axis=1)])
        a, b, c = faces.T
        ab, bc, ca = middle.T
        faces = np.concatenate([np.stack(t, 1) for t in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    return vertices, faces


def mesh_data(name):
    """(vertices, triangles) of a benchmark mesh by name."""
    if name.startswith("bunny"):
        vertices, faces = real_meshes.load(os.path.join(real_meshes.ensure(MESHES), "bunny.obj"))
        times = {"bunny": 0, "bunny16": 2, "bunny64": 3}[name]
        return midpoint_subdivided(vertices, faces, times)
    if name == "sculpt":
        vertices, faces = icosphere(8)
        return sculpt(vertices), faces
    raise ValueError(name)


LABEL = {"bunny": "bunny scan", "bunny16": "bunny, subdivided", "bunny64": "bunny, subdivided", "sculpt": "rough sculpt"}


def setup_memory(name, tool):
    """(MiB, CPU seconds) of setting `tool` up on mesh `name` in a fresh process: the resident
    memory the set-up holds (its objects alive), beyond that of the loaded mesh."""
    out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", name, tool],
                         capture_output=True, text=True, check=True)
    found = json.loads(out.stdout.strip().splitlines()[-1])
    return found["held"] / 2 ** 20, found["seconds"]


def resident_bytes():
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def child(name, which):
    """Run by setup_memory: load the mesh, set one tool up, print the memory it holds and its CPU
    seconds."""
    import gc
    vertices, faces = mesh_data(name)
    gc.collect()
    before = resident_bytes()
    start = time.process_time()
    if which == "ours":
        tool = MeshSurface(vertices, triangles=faces)
        tool.shortest_paths.graph.diagonal_length   # the search graph, measured
        tool.exact_geodesics.tables()
    else:
        import potpourri3d
        tool = potpourri3d.EdgeFlipGeodesicSolver(vertices, faces)
    seconds = time.process_time() - start
    gc.collect()
    print(json.dumps({"held": resident_bytes() - before, "seconds": seconds, "alive": tool is not None}))


def vertex_pairs(mesh, rng, count, near):
    """Vertex pairs of the mesh: near ones 2.5–15% of its size apart, far ones anywhere."""
    vertices = np.unique(mesh.triangles)
    pairs = []
    while len(pairs) < count:
        i = int(rng.choice(vertices))
        if near:
            offset = np.linalg.norm(mesh.vertices - mesh.vertices[i], axis=1)
            j = int(np.argmin(np.abs(offset - rng.uniform(0.025, 0.15) * mesh.scale)))
        else:
            j = int(rng.choice(vertices))
        if i != j:
            pairs.append((i, j))
    return pairs


def exact_distance(mesh, i, j, length):
    """MMP's distance between vertices i and j, on the triangles that meet the ellipsoid of
    `length` (which holds every path no longer)."""
    import pygeodesic.geodesic as pygeodesic
    corners = mesh.vertices[mesh.triangles]
    a, b = mesh.vertices[i], mesh.vertices[j]
    reach = np.linalg.norm(corners - a, axis=2) + np.linalg.norm(corners - b, axis=2)
    longest = np.max(np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2), axis=1)
    keep = mesh.triangles[reach.min(axis=1) - 2 * longest <= length * (1 + 1e-9)]
    used = np.unique(keep)
    number = np.full(len(mesh.vertices), -1)
    number[used] = np.arange(len(used))
    oracle = pygeodesic.PyGeodesicAlgorithmExact(np.ascontiguousarray(mesh.vertices[used]), number[keep])
    distance, _ = oracle.geodesicDistance(int(number[i]), int(number[j]))
    return distance


def cpu(function):
    start = time.process_time()
    result = function()
    return result, time.process_time() - start


def compare_paths(mesh, solver, pairs, rounds, oracle):
    """Per method (exact, locally shortest, potpourri3d): the seconds of every round, and the
    ratios of each method's length to MMP's (None without the oracle)."""
    points = [mesh.at_vertices(np.array([mesh.topology.vertex_label[i], mesh.topology.vertex_label[j]]))
              for i, j in pairs]
    seconds = {"exact": [], "local": [], "potpourri3d": []}
    lengths = {}
    for _ in range(rounds):
        mesh.forget_paths()
        found, spent = cpu(lambda: [mesh.path(a, b) for a, b in points])
        seconds["exact"].append(spent)
        lengths["exact"] = [p.length for p in found]
        found, spent = cpu(lambda: [mesh.path(a, b, exact=False) for a, b in points])
        seconds["local"].append(spent)
        lengths["local"] = [p.length for p in found]
        found, spent = cpu(lambda: [solver.find_geodesic_path(i, j) for i, j in pairs])
        seconds["potpourri3d"].append(spent)
        lengths["potpourri3d"] = [polyline_length(p) for p in found]
    ratios = None
    if oracle:
        truth = np.array([exact_distance(mesh, i, j, length) for (i, j), length in zip(pairs, lengths["exact"])])
        ratios = {kind: np.array(value) / truth for kind, value in lengths.items()}
    return seconds, ratios


def cubic_seconds(mesh, controls, phi, rounds):
    times = []
    for _ in range(rounds):
        mesh.forget_paths()
        _, spent = cpu(lambda: mf.bezier(phi, controls, np.linspace(0, 1, 128)))
        times.append(spent)
    return times


def cubic_controls(mesh, rng, spread):
    """Four control points starting at a random vertex, each leg about `spread` of the mesh's size
    long, turning by up to 60°; bound to the surface."""
    start = mesh.vertices[int(rng.choice(np.unique(mesh.triangles)))]
    points, heading = [start], rng.normal(size=3)
    for _ in range(3):
        heading = heading / np.linalg.norm(heading) + 0.6 * rng.normal(size=3)
        points.append(points[-1] + spread * mesh.scale * heading / np.linalg.norm(heading))
    return mesh.closest_points(np.array(points))[0]


def ratio(ours, theirs):
    return statistics.median(a / b for a, b in zip(ours, theirs))


def exact_count(ratios, kind):
    return "—" if ratios is None else f"{int(np.sum(np.abs(ratios[kind] - 1) <= EXACT))}/{len(ratios[kind])}"


def worst(ratios, kind):
    return "—" if ratios is None else f"{ratios[kind].max():.6f}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--meshes", nargs="+", default=["bunny", "bunny16", "sculpt", "bunny64"])
    parser.add_argument("--near", type=int, default=10)
    parser.add_argument("--far", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--no-oracle", action="store_true", help="skip the MMP exactness counts")
    parser.add_argument("--out", default=os.path.join(REPO, "docs", "benchmarks", "mesh.md"))
    args = parser.parse_args(argv)
    import potpourri3d
    rows = []

    def row(*cells):
        rows.append("| " + " | ".join(str(c) for c in cells) + " |")
        print(rows[-1], flush=True)

    row("mesh", "triangles", "operation", "ours (s)", "potpourri3d (s)", "ours ÷ potpourri3d",
        "exact: ours", "worst ours ÷ MMP", "exact: potpourri3d", "worst potpourri3d ÷ MMP")
    rows.append("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for name in args.meshes:
        vertices, faces = mesh_data(name)
        label, count = LABEL[name], f"{len(faces):,}"
        ours_mib, ours_setup = setup_memory(name, "ours")
        theirs_mib, theirs_setup = setup_memory(name, "potpourri3d")
        row(label, count, "set-up (s; MiB held)", f"{ours_setup:.3g}; {ours_mib:.0f}", f"{theirs_setup:.3g}; "
            f"{theirs_mib:.0f}", f"{ours_setup / theirs_setup:.2f}; {ours_mib / max(theirs_mib, 1.0):.2f}",
            "", "", "", "")
        mesh = MeshSurface(vertices, triangles=faces)
        mesh.shortest_paths.graph.diagonal_length, mesh.exact_geodesics.tables()
        solver = potpourri3d.EdgeFlipGeodesicSolver(mesh.vertices, mesh.triangles)
        rng = np.random.default_rng(2026)
        for near, count_pairs in ((True, args.near), (False, args.far)):
            if not count_pairs:
                continue
            pairs = vertex_pairs(mesh, rng, count_pairs, near)
            seconds, ratios = compare_paths(mesh, solver, pairs, args.rounds, not args.no_oracle)
            what = "near" if near else "far"
            theirs = seconds["potpourri3d"]
            row(label, count, f"{len(pairs)} {what} paths, Shortest (exact)", f"{min(seconds['exact']):.3g}",
                f"{min(theirs):.3g}", f"{ratio(seconds['exact'], theirs):.1f}", exact_count(ratios, "exact"),
                worst(ratios, "exact"), exact_count(ratios, "potpourri3d"), worst(ratios, "potpourri3d"))
            row(label, count, f"{len(pairs)} {what} paths, Locally Shortest", f"{min(seconds['local']):.3g}",
                f"{min(theirs):.3g}", f"{ratio(seconds['local'], theirs):.1f}", exact_count(ratios, "local"),
                worst(ratios, "local"), "", "")
        for spread, how in ((0.1, "nearby"), (0.3, "scattered")):
            controls = cubic_controls(mesh, rng, spread)
            for phi, kind in ((mesh.geodesic, "Shortest"), (mesh.locally_shortest_geodesic, "Locally Shortest")):
                times = cubic_seconds(mesh, controls, phi, args.rounds)
                row(label, count, f"128-sample cubic, direct, {how} controls, {kind}", f"{min(times):.3g}", "", "",
                    "", "", "", "")
    write(args.out, rows)


def write(path, rows):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    cpu_model = next((line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if "model name" in line),
                     platform.processor()) if os.path.exists("/proc/cpuinfo") else platform.processor()
    with open(path, "w") as out:
        out.write("# Mesh geodesics: measurements\n\n")
        out.write(f"Written by `bench/bench_mesh_exact.py` on {datetime.date.today().isoformat()}: {cpu_model}, "
                  f"{os.cpu_count()} cores, one thread; Python {platform.python_version()}, numpy {np.__version__}.\n\n")
        out.write(__doc__.split("\n\n", 1)[1].split("\n\n", 1)[1].strip() + "\n\n")
        out.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(sys.argv[2], sys.argv[3])
    else:
        main()
