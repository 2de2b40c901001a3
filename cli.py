"""The command line: `blender -c manifold_bezier <subcommand> ...` (registered with
bpy.utils.register_cli_command), and the same entry as a function, `main(argv)`, for scripts
and for the bpy module on a machine without a Blender binary.

Exit status: 0 done, 1 failed (the reason on stderr), 2 bad arguments (argparse's message).
"""

import argparse
import sys

import bpy

from . import figures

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
    return top


def run_figures(args):
    chosen = args.only if args.only is not None else figures.chosen()
    written, skipped, failed = figures.render(chosen, args.out, tuple(args.resolution), args.samples, args.engine,
                                              report=lambda line: print(line, flush=True))
    print(f"{len(written)} rendered, {len(skipped)} not yet available, {len(failed)} failed", flush=True)
    for figure, reason in failed:
        print(f"figure {figure.number} failed: {reason}", file=sys.stderr)
    return 1 if failed else 0


def main(argv=None):
    """Run the command line on `argv` (default: sys.argv[1:]); returns the exit status."""
    try:
        args = parser().parse_args(sys.argv[1:] if argv is None else list(argv))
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
