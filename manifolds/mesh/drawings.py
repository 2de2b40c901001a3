"""2D drawings onto a mesh surface round an anchor, through the exponential map there.

A point p of the drawing (after its placement: position, rotation, scale) goes to exp_a(p), the
end of the straightest geodesic from the anchor a along the tangent vector p (Fig. 4 of the
paper; at a vertex, its polar map), in the tangent frame of the anchor's triangle (x along its
first edge, rotated by the placement's angle). A Bézier segment of the drawing is carried over as
the de Casteljau curve on the surface of its mapped control points (Definition 2), with the
chosen geodesic: so curved paths stay curved and lines are geodesics, rather than projected
samples. On a plane the map is an isometry and the drawing comes back as it was.
"""

from dataclasses import dataclass

import numpy as np

from ..decasteljau import bezier
from ..errors import ManifoldError
from .curves import geodesic_function


@dataclass
class Placement:
    """Where a drawing goes: 2D point `origin` of the drawing sits at the anchor, the drawing
    turned by `rotation` (radians, counter-clockwise about the normal) and scaled by `scale`."""
    origin: tuple = (0.0, 0.0)
    rotation: float = 0.0
    scale: float = 1.0


def tangent_vectors(surface, anchor, points, placement):
    """The tangent vectors (k, 3) at the anchor (4,) of 2D points (k, 2) under the placement."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2) - np.asarray(placement.origin, dtype=np.float64)
    if not placement.scale > 0:
        raise ManifoldError(f"drawing: the scale must be positive (got {placement.scale})")
    angles = np.arctan2(points[:, 1], points[:, 0]) + placement.rotation
    lengths = placement.scale * np.hypot(points[:, 0], points[:, 1])
    return surface.tangent_directions(anchor, angles) * lengths[:, None]


def map_points(surface, anchor, points, placement=Placement()):
    """Surface points (k, 4): exp at the anchor of the placed 2D points (k, 2)."""
    anchor = surface.check(np.asarray(anchor, dtype=np.float64), "anchor")
    vectors = tangent_vectors(surface, anchor, points, placement)
    return surface.exp(np.broadcast_to(anchor, (len(vectors), 4)), vectors)


def map_drawing(surface, anchor, strokes, placement=Placement(), geodesic="SHORTEST", samples=16, progress=None):
    """Each stroke (svg_paths.Stroke) as a polyline of surface points (m, 4): its segments'
    control points mapped, each segment then evaluated as a de Casteljau curve on the surface at
    `samples` parameters (junctions not repeated). Returns [(points, closed)]. The control points
    of the whole drawing are mapped at once, and the segments of one degree evaluated together
    (their geodesics searched in the same batches); `progress` hears the share done."""
    if samples < 2:
        raise ManifoldError(f"drawing: need at least 2 samples per segment, got {samples}")
    phi = geodesic_function(surface, geodesic)
    t = np.linspace(0.0, 1.0, int(samples))
    segments = [np.asarray(segment, dtype=np.float64).reshape(-1, 2) for stroke in strokes for segment in stroke.segments]
    if not segments:
        return [(np.zeros((0, 4)), stroke.closed) for stroke in strokes]
    mapped = map_points(surface, anchor, np.concatenate(segments), placement)
    starts = np.cumsum([0] + [len(segment) for segment in segments])
    curves = [None] * len(segments)
    degrees = sorted({len(segment) for segment in segments})
    for done, count in enumerate(degrees):
        chosen = [i for i, segment in enumerate(segments) if len(segment) == count]
        controls = np.stack([mapped[starts[i]:starts[i + 1]] for i in chosen])
        for i, curve in zip(chosen, bezier(phi, controls, t)):
            curves[i] = curve
        if progress is not None:
            progress((done + 1) / len(degrees))
    out, next_segment = [], 0
    for stroke in strokes:
        parts = curves[next_segment:next_segment + len(stroke.segments)]
        next_segment += len(stroke.segments)
        joined = np.concatenate([parts[0]] + [part[1:] for part in parts[1:]]) if parts else np.zeros((0, 4))
        out.append((joined, stroke.closed))
    return out


def angle_of(surface, anchor, direction):
    """The angle (radians) of a 3D direction (3,), projected onto the anchor's triangle, from
    that triangle's first edge: the rotation that puts a drawing's x axis along the direction.
    A direction along the normal has no projection: an error."""
    anchor = surface.check(np.asarray(anchor, dtype=np.float64), "anchor")
    along, across = surface.tangent_directions(anchor, np.array([0.0, np.pi / 2]))
    direction = np.asarray(direction, dtype=np.float64)
    x, y = float(direction @ along), float(direction @ across)
    if np.hypot(x, y) <= 1e-9 * max(np.linalg.norm(direction), 1e-300):
        raise ManifoldError("drawing: the direction is along the surface's normal at the anchor")
    return float(np.arctan2(y, x))
