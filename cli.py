"""The command line: `blender -c manifold_bezier <subcommand> ...` (registered with
bpy.utils.register_cli_command), and the same entry as a function, `main(argv)`, for scripts
and for the bpy module on a machine without a Blender binary.

Exit status: 0 done, 1 failed (the reason on stderr), 2 bad arguments (argparse's message).
"""

import argparse
import os
import re
import sys

import bpy

from . import api, figures, manifolds

PROG = "blender -c manifold_bezier"
ENGINES = tuple(figures.stage.ENGINES)


def _figure_list(text):
    """'1,3,7' or '4-6' as figure numbers."""
    numbers = []
    for part in (p.strip() for p in text.split(",")):
        low, dash, high = part.partition("-")
        try:
            first, last = int(low), int(high if dash else low)
        except ValueError:
            raise argparse.ArgumentTypeError(f"cannot read {part!r}: use numbers like 1,3,7 or ranges like 4-6")
        if first > last:
            raise argparse.ArgumentTypeError(f"cannot read {part!r}: a range runs from low to high")
        numbers.extend(range(first, last + 1))
    try:
        return figures.chosen(numbers)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _positive(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _existing(*suffixes):
    """An argument type: a path to an existing file with one of `suffixes`."""
    def check(text):
        if not text.lower().endswith(suffixes):
            raise argparse.ArgumentTypeError(f"{text}: expected a {' / '.join(suffixes)} file")
        if not os.path.isfile(text):
            raise argparse.ArgumentTypeError(f"{text}: no such file")
        return os.path.abspath(text)
    return check


def _control(text):
    """A control point: a vertex index (12) or a position x,y,z (0.1,0,-2)."""
    text = text.strip()
    try:
        if "," not in text:
            return int(text)
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"cannot read {text!r}: a vertex index like 12 or a position like "
                                         "0.1,0,-2") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"cannot read {text!r}: a position has three coordinates x,y,z")
    return values


def _output(text):
    if not text.lower().endswith(OUTPUTS):
        raise argparse.ArgumentTypeError(f"{text}: write a .blend, .obj, .csv or .npy file")
    return os.path.abspath(text)


def _flag(choice):
    """An operator's choice as the command line spells it: LOCALLY_SHORTEST as locally-shortest."""
    return choice.lower().replace("_", "-")


MESH_FILES = (".obj", ".ply", ".stl", ".blend")
OUTPUTS = (".blend", ".obj", ".csv", ".npy")


def _figures_epilog():
    lines = ["figures:"]
    for figure in figures.FIGURES:
        state = "" if figure.build else f"  (not yet available: {figure.missing})"
        lines.append(f"  {figure.number}  {figure.caption}{state}")
    return "\n".join(lines)


def parser():
    top = argparse.ArgumentParser(prog=PROG, description="Manifold Bézier: the de Casteljau algorithm on manifolds, "
                                                         "headless.")
    commands = top.add_subparsers(dest="command", metavar="<subcommand>", required=True)
    shown = commands.add_parser("figures", help="build and render the paper's figures, each to a PNG and a .blend",
                                description="Build the figures of 'De Casteljau's algorithm on manifolds' from the "
                                            "extension's tools on generated geometry, render each to "
                                            "figure_<k>.png and save it as figure_<k>.blend.",
                                epilog=_figures_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    shown.add_argument("--only", type=_figure_list, metavar="LIST", help="which figures, as 1,3,7 or 4-6 (default: all)")
    shown.add_argument("--out", default="figures", metavar="DIR", help="where the PNGs and .blend files go "
                                                                       "(default: ./figures)")
    shown.add_argument("--resolution", nargs=2, type=_positive, default=(960, 640), metavar=("W", "H"),
                       help="image size in pixels (default: 960 640)")
    shown.add_argument("--samples", type=_positive, default=16, help="anti-aliasing (Workbench) or path-tracing "
                                                                     "(Cycles) samples (default: 16)")
    shown.add_argument("--engine", choices=ENGINES, default="workbench", help="render engine (default: workbench)")
    shown.set_defaults(run=run_figures)

    again = commands.add_parser("rebuild", help="re-evaluate the live objects of a .blend file",
                                description="Open a .blend file, re-evaluate every live object in it (curves, "
                                            "surfaces, tensor curves, baked motions) against its meshes and "
                                            "empties as they are now (as a pipeline does after a mesh changed "
                                            "upstream) and report what changed or failed.")
    again.add_argument("file", type=_existing(".blend"), metavar="FILE.blend")
    again.add_argument("--save", action="store_true", help="save the file afterwards (default: only report)")
    again.set_defaults(run=run_rebuild)

    one = commands.add_parser("curve", help="a curve on a mesh from a file, written as .blend and/or a polyline",
                              description="Import a mesh (.obj, .ply, .stl, or an object of a .blend file, in "
                                          "its own coordinates), draw a Bézier curve on its surface through the "
                                          "control points, and write it as a .blend (mesh and live curve) "
                                          "and/or a polyline (.obj, .csv, .npy).")
    one.add_argument("mesh_file", type=_existing(*MESH_FILES), metavar="MESH_FILE")
    one.add_argument("--object", metavar="NAME", help="the mesh object of a .blend file (default: its only mesh)")
    one.add_argument("--controls", type=_control, nargs="+", required=True, metavar="C",
                     help="vertex indices (12 40 7) or positions x,y,z (0,0.1,1 -1,0,0), all of one kind")
    one.add_argument("--geodesic", choices=[_flag(c) for c in api.GEODESICS], default="shortest")
    one.add_argument("--evaluation", choices=[_flag(c) for c in api.EVALUATIONS], default="direct")
    one.add_argument("--samples", type=_positive, default=64, help="points along each segment (default: 64)")
    one.add_argument("--depth", type=int, default=6, help="subdivision depth (default: 6)")
    one.add_argument("--layout", choices=[_flag(c) for c in api.LAYOUTS], default="single",
                     help="one curve through every control point, or a C0 or C1 chain (default: single)")
    one.add_argument("--degree", type=_positive, default=3, help="degree of each segment of a chain (default: 3)")
    one.add_argument("--closed", action="store_true", help="close the curve back to its first point")
    one.add_argument("--offset", type=float, default=0.0, help="lift off the surface along its normal (default: 0)")
    one.add_argument("--out", type=_output, nargs="+", required=True, metavar="FILE",
                     help="where to write: .blend and/or .obj, .csv, .npy polylines")
    one.set_defaults(run=run_curve)
    return top


def run_figures(args):
    chosen = args.only if args.only is not None else figures.chosen()
    written, skipped, failed = figures.render(chosen, args.out, tuple(args.resolution), args.samples, args.engine,
                                              report=lambda line: print(line, flush=True))
    print(f"{len(written)} rendered, {len(skipped)} not yet available, {len(failed)} failed", flush=True)
    for figure, reason in failed:
        print(f"figure {figure.number} failed: {reason}", file=sys.stderr)
    return 1 if failed else 0


def run_rebuild(args):
    bpy.ops.wm.open_mainfile(filepath=args.file, load_ui=False)
    results = api.rebuild(report=lambda line: print(line, flush=True))
    counts = {outcome: sum(r.outcome == outcome for r in results) for outcome in ("changed", "unchanged", "failed")}
    print(f"{len(results)} live object{'' if len(results) == 1 else 's'}: {counts['changed']} changed, {counts['unchanged']} unchanged, "
          f"{counts['failed']} failed", flush=True)
    if args.save:
        bpy.ops.wm.save_mainfile(filepath=args.file)
        print(f"saved {args.file}", flush=True)
    for result in results:
        if result.outcome == 'failed':
            print(str(result), file=sys.stderr)
    return 1 if counts["failed"] else 0


def _import_mesh(path, name):
    """The mesh object of a file, in the file's own coordinates (no axis conversion)."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix == ".blend":
        bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
        meshes = [obj for obj in bpy.context.scene.objects if obj.type == 'MESH']
    else:
        bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
        importer = {".obj": bpy.ops.wm.obj_import, ".ply": bpy.ops.wm.ply_import, ".stl": bpy.ops.wm.stl_import}[suffix]
        importer(filepath=path, forward_axis='Y', up_axis='Z')
        meshes = [obj for obj in bpy.context.scene.objects if obj.type == 'MESH']
    if name is not None:
        found = [obj for obj in meshes if obj.name == name]
        if not found:
            raise manifolds.ManifoldError(f"{path} has no mesh object {name!r} (its meshes: "
                                              f"{', '.join(o.name for o in meshes) or 'none'})")
        return found[0]
    if len(meshes) != 1:
        raise manifolds.ManifoldError(f"{path} holds {len(meshes)} mesh objects"
                                          + (f" ({', '.join(o.name for o in meshes)}): choose one with --object"
                                             if meshes else ""))
    return meshes[0]


def run_curve(args):
    mesh = _import_mesh(args.mesh_file, args.object)
    options = dict(geodesic=args.geodesic, evaluation=args.evaluation, layout=args.layout)
    options = {name: value.upper().replace("-", "_") for name, value in options.items()}
    curve = api.curve_on_mesh(mesh, args.controls, samples=args.samples, depth=args.depth, degree=args.degree,
                              cyclic=args.closed, offset=args.offset, **options)
    points = api.world_points(curve)
    print(f"curve of {len(points)} points on {mesh.name} ({len(mesh.data.polygons)} faces)", flush=True)
    for path in args.out:
        if path.lower().endswith(".blend"):
            bpy.ops.wm.save_as_mainfile(filepath=path)
        else:
            api.write_polyline(path, points)
        print(f"wrote {path}", flush=True)
    return 0


def _positions_unmistaken(argv):
    """Positions like -0.5,0,1 would read as options: a leading space keeps them values."""
    return [" " + token if POSITION.match(token) else token for token in argv]


POSITION = re.compile(r"^-[0-9.]+([eE][-+]?[0-9]+)?,")


def main(argv=None):
    """Run the command line on `argv` (default: sys.argv[1:]); returns the exit status."""
    try:
        args = parser().parse_args(_positions_unmistaken(sys.argv[1:] if argv is None else list(argv)))
    except SystemExit as stop:                 # --help (0) or a bad argument (2, message printed)
        return int(stop.code or 0)
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 1
    except Exception as error:                 # the reason, not a traceback, for a pipeline's log
        print(f"{PROG} {args.command}: {type(error).__name__}: {error}", file=sys.stderr)
        return 1


_handle = None


def register():
    global _handle
    _handle = bpy.utils.register_cli_command("manifold_bezier", main)


def unregister():
    global _handle
    if _handle is not None:
        bpy.utils.unregister_cli_command(_handle)
        _handle = None
