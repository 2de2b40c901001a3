"""The figures of 'De Casteljau's algorithm on manifolds' (Nava-Yazdani and Polthier 2013), each
built in a fresh scene from the extension's own tools and engine on generated geometry (no user
file needed), rendered to a PNG and saved as a .blend."""

import os
import time
from dataclasses import dataclass

from . import canals, motions, nets, on_meshes, stage, tensors


@dataclass(frozen=True)
class Figure:
    number: int
    caption: str           # the paper's caption
    build: object = None   # builds the figure's scene in a fresh one; None while its feature is missing
    missing: str = ""      # why it is not available yet

    @property
    def name(self):
        return f"figure_{self.number}"


FIGURES = (
    Figure(1, "Geodesic Bézier curve on a torus", on_meshes.figure_1),
    Figure(2, "Projection onto SE(3) refining the poses of a rigid body", motions.figure_2),
    Figure(3, "Diffusion tensors visualised as ellipsoids", tensors.figure_3),
    Figure(4, "exp: straightest geodesics", on_meshes.figure_4),
    Figure(5, "log: shortest geodesics", on_meshes.figure_5),
    Figure(6, "Bézier curve on a polyhedron", on_meshes.figure_6),
    Figure(7, "Canal surface", canals.figure_7),
    Figure(8, "Canal surface with its circles' normals as control points", canals.figure_8),
    Figure(9, "Bi-cubic Chebyshev net on the 2-sphere and its K-surface", nets.figure_9),
)
BY_NUMBER = {figure.number: figure for figure in FIGURES}


def chosen(numbers=None):
    """The figures of `numbers` (all when None), in order; ValueError naming a number the paper
    does not have."""
    if numbers is None:
        return list(FIGURES)
    unknown = sorted(set(numbers) - set(BY_NUMBER))
    if unknown:
        raise ValueError(f"the paper has no figure {unknown[0]} (figures 1-{len(FIGURES)})")
    return [BY_NUMBER[n] for n in sorted(set(numbers))]


def render(figures, out_dir, resolution=(960, 640), samples=16, engine="workbench", report=print):
    """Build, render and save each figure in `figures` (Figure objects) into `out_dir` as
    figure_<k>.png and figure_<k>.blend, reporting progress with `report` (figure k of n, seconds).
    Returns (written [(figure, png, blend)], skipped [(figure, reason)], failed [(figure, reason)])."""
    written, skipped, failed = [], [], []
    for index, figure in enumerate(figures, start=1):
        head = f"figure {figure.number} ({index} of {len(figures)}): {figure.caption}"
        if figure.build is None:
            skipped.append((figure, figure.missing))
            report(f"{head}: skipped, {figure.missing}")
            continue
        started = time.perf_counter()
        try:
            stage.fresh_scene()
            figure.build()
            stage.configure(resolution, samples, engine)
            png, blend = (os.path.join(out_dir, f"{figure.name}.{ext}") for ext in ("png", "blend"))
            stage.render_and_save(png, blend)
        except Exception as error:                      # one figure's failure does not stop the rest
            failed.append((figure, f"{type(error).__name__}: {error}"))
            report(f"{head}: failed, {type(error).__name__}: {error}")
            continue
        written.append((figure, png, blend))
        report(f"{head}: {time.perf_counter() - started:.1f} s, {png}")
    return written, skipped, failed
