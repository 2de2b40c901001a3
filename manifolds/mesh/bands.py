"""Geodesic bands round a curve on a mesh: the exact distance from the curve to every vertex
within a radius, and a weight that falls off with it (a mask, a vertex group).

The curve is its Track (tracks.py): its samples and its crossings with edges, joined by straight
pieces in triangles. Its points are the sources of one exact window search (exact.py, the
distance field) that stops at the radius, so only the band is visited. `spacing` adds points
along each piece, at most that far apart: the distance to the continuous curve then lies between
the distance to its points less spacing / 2 and that distance.
"""

import numpy as np

from ..errors import ManifoldError
from .tracks import trace

FALLOFFS = ("LINEAR", "SMOOTH", "SPHERE", "CONSTANT")


def curve_points(surface, track, spacing=None):
    """The track's nodes (n, 4), with points added along its pieces at most `spacing` apart."""
    if spacing is None:
        return track.nodes
    if not spacing > 0:
        raise ManifoldError(f"band: the spacing must be positive (got {spacing})")
    triangles, starts, ends = track.segments(surface)
    corners = surface.vertices[surface.triangles[triangles]]
    lengths = np.linalg.norm(np.einsum("ni,nij->nj", ends - starts, corners), axis=1)
    counts = np.maximum(np.ceil(lengths / spacing).astype(np.int64), 1)
    piece = np.repeat(np.arange(len(triangles)), counts - 1)
    step = np.arange(len(piece)) - np.repeat(np.cumsum(counts - 1) - (counts - 1), counts - 1) + 1
    fraction = (step / counts[piece])[:, None]
    inner = (1.0 - fraction) * starts[piece] + fraction * ends[piece]
    added = np.concatenate([triangles[piece, None].astype(np.float64), inner], axis=1)
    return np.concatenate([track.nodes, added])


def distances(surface, points, radius, closed=False, spacing=None):
    """The exact geodesic distance from the curve through surface points `points` (k, 4) to
    every input vertex within `radius`: (input vertex indices (m,), distances (m,)). Vertices
    welded at ingestion all get their welded vertex's distance."""
    track = trace(surface, points, closed=closed)
    welded, found = surface.exact_geodesics.distance_field(curve_points(surface, track, spacing), radius)
    at = np.full(len(surface.vertices), np.inf)
    at[welded] = found
    per_input = at[surface.input_vertex]
    inside = np.flatnonzero(np.isfinite(per_input))
    return inside, per_input[inside]


def falloff(distance, radius, kind="SMOOTH"):
    """Weights in [0, 1] for distances within a radius: 1 on the curve, 0 at the radius."""
    if kind not in FALLOFFS:
        raise ManifoldError(f"band: falloff {kind!r} is none of {', '.join(FALLOFFS)}")
    x = np.clip(1.0 - np.asarray(distance, dtype=np.float64) / radius, 0.0, 1.0)
    if kind == "LINEAR":
        return x
    if kind == "SMOOTH":
        return x * x * (3.0 - 2.0 * x)
    if kind == "SPHERE":
        return np.sqrt(np.maximum(1.0 - (1.0 - x) ** 2, 0.0))
    return (x > 0).astype(np.float64)
