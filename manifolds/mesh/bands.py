"""Geodesic bands round a curve on a mesh: the exact distance from the curve to every vertex
within a radius, and a weight that falls off with it (a mask, a vertex group).

The curve is its Track (tracks.py): its samples and its crossings with edges, joined by straight
pieces in triangles. Its nodes are point sources and its pieces straight sources (strips.py) of
one exact window search (exact.py, the distance field) that stops at the radius, so only the
band is visited: the distance is to the continuous curve, not to its points.
"""

import numpy as np

from ..errors import ManifoldError
from .tracks import trace

FALLOFFS = ("LINEAR", "SMOOTH", "SPHERE", "CONSTANT")


def distances(surface, points, radius, closed=False):
    """The exact geodesic distance from the curve through surface points `points` (k, 4) to
    every input vertex within `radius`: (input vertex indices (m,), distances (m,)). Vertices
    welded at ingestion all get their welded vertex's distance."""
    return track_distances(surface, trace(surface, points, closed=closed), radius)


def track_distances(surface, track, radius):
    """`distances` from a curve already traced (a Track)."""
    welded, found = surface.exact_geodesics.distance_field(track.nodes, radius, pieces=track.segments(surface))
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
