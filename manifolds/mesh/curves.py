"""Curves on a mesh surface: control points bound to the surface, then one spline through the
engine with the chosen geodesic (Fig. 4 and 5 of the paper), lifted along the surface normal."""

import hashlib

import numpy as np

from .. import splines
from ..errors import ManifoldError

GEODESICS = ("SHORTEST", "STRAIGHTEST", "TANGENT_PROJECTION")
#: The geodesics whose Φ_t(x, y) goes on past t ∈ [0, 1] as far as Aitken's interpolating
#: evaluation needs (parameters up to ±n for n + 1 points): the shortest path between two points
#: ends at them, and a tangent step n times as long rarely drops back onto the surface.
#: Geodesic kinds whose Φ_t goes on past t in [0, 1] (Aitken's interpolation asks for it): the
#: straightest walk, and the shortest paths, which go on straightest past their ends.
CONTINUED = ("SHORTEST", "STRAIGHTEST")
INTERPOLATE_NEEDS = ("Interpolate needs a geodesic that goes on past its end points: choose Shortest or Straightest, or the "
                     "Direct or Subdivision evaluation")
TANGENT_PROJECTION_FAILED = (
    "Tangent Projection failed: the surface bends too much between neighbouring control points for a step in "
    "the tangent plane to drop back onto it; add control points between them or move them closer, or choose "
    "Straightest or Shortest")


def evaluations_for(geodesic):
    """The evaluations a geodesic kind can serve."""
    return splines.EVALUATIONS if geodesic in CONTINUED else tuple(e for e in splines.EVALUATIONS
                                                                   if e != "INTERPOLATE")


def fingerprint(vertices, triangles):
    """A short digest of a mesh's positions and triangles: equal digests, equal surfaces."""
    return fingerprints(vertices, triangles)[0]


def fingerprints(vertices, triangles):
    """Short digests of a mesh: (of its positions and triangles: equal digests, equal surfaces; of
    its vertex count and triangles alone: equal digests, equal connectivity)."""
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    digest = hashlib.blake2b(digest_size=16)
    digest.update(f"{len(vertices)} {triangles.shape}".encode())
    digest.update(triangles)         # its buffer: a copy would hold the interpreter lock meanwhile
    connectivity = digest.hexdigest()
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    digest.update(str(vertices.shape).encode())
    digest.update(vertices)
    return digest.hexdigest(), connectivity


def placement(matrix):
    """An affine map (4, 4) as (rotation Q (3, 3), stretch S (3, 3), translation t (3,)) with
    x ↦ Q S x + t: S symmetric positive definite, Q orthogonal (a reflection when the map reverses
    orientation), the polar decomposition. A mesh under S is congruent to the mesh under the whole
    map (Q and t are an isometry), so its geodesics are the world's, moved by Q and t."""
    matrix = np.asarray(matrix, dtype=np.float64)
    linear = matrix[:3, :3]
    u, sigma, vt = np.linalg.svd(linear)
    if sigma.min() <= 1e-12 * max(sigma.max(), 1e-300):
        raise ManifoldError(f"object matrix: flattened (scale {sigma.min():.3g} along one axis); "
                            "give the object a non-zero scale on every axis")
    rotation = u @ vt
    stretch = (vt.T * sigma) @ vt
    return rotation, 0.5 * (stretch + stretch.T), matrix[:3, 3].copy()


def kept_triangles(surface, triangles):
    """Which of the input triangles (T, 3) the surface kept, in its order: (indices into the input
    of each surface triangle (T',), surface triangle of each input one or −1 (T,)). The surface
    drops the triangles that welding collapses; other checks it makes are checked here too."""
    triangles = np.asarray(triangles, dtype=np.int64)
    welded = surface.input_vertex[triangles]
    collapsed = (welded[:, 0] == welded[:, 1]) | (welded[:, 1] == welded[:, 2]) | (welded[:, 2] == welded[:, 0])
    kept = np.flatnonzero(~collapsed)
    if len(kept) != len(surface.triangles) or not np.array_equal(welded[kept], surface.triangles):
        raise ManifoldError("mesh: the surface's triangles are not the input's less the collapsed ones")
    numbering = np.full(len(triangles), -1, dtype=np.int64)
    numbering[kept] = np.arange(len(kept))
    return kept, numbering


def pinned_points(numbering, triangles, barycentric):
    """Surface points (k, 4) for control points stored as (input triangle (k,), barycentric
    coordinates (k, 3)), NaN rows where the triangle is not one the surface kept or the
    coordinates are not barycentric. Coordinates stored in single precision are rescaled to sum
    to 1 where they are off by more than rounding, so that kept points stay bit for bit."""
    triangles = np.asarray(triangles, dtype=np.int64)
    barycentric = np.asarray(barycentric, dtype=np.float64).reshape(-1, 3)
    inside = (triangles >= 0) & (triangles < len(numbering))
    surface_triangle = np.where(inside, numbering[np.clip(triangles, 0, max(len(numbering) - 1, 0))], -1)
    total = barycentric.sum(axis=1)
    usable = (surface_triangle >= 0) & np.all(np.isfinite(barycentric), axis=1)
    usable &= (np.abs(total - 1.0) < 1e-6) & (barycentric.min(axis=1) >= 0)
    scale = np.where(usable & (np.abs(total - 1.0) > 1e-15), total, 1.0)
    points = np.concatenate([surface_triangle[:, None].astype(np.float64), barycentric / scale[:, None]], axis=1)
    points[~usable] = np.nan
    return points


def geodesic_function(surface, geodesic):
    """The basic function Φ of a mesh surface for a geodesic kind."""
    if geodesic not in GEODESICS:
        raise ManifoldError(f"geodesic: expected one of {', '.join(GEODESICS)}, got {geodesic!r}")
    return {"SHORTEST": surface.geodesic, "STRAIGHTEST": surface.straightest_geodesic,
            "TANGENT_PROJECTION": surface.tangent_projection}[geodesic]


def bind(surface, positions, points=None, tolerance=None):
    """Surface points (k, 4) for control points given as positions (k, 3) and, where known, the
    surface points they were bound to before (k, 4) or None.

    A stored surface point is kept where it still lies on this surface at its position (the same
    mesh, the point not moved), its barycentric coordinates scaled to sum to 1 (they may have been
    stored in single precision); every other control rebinds to the surface point nearest its
    position (after a sculpt, an edit, a modifier change, or a moved control)."""
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    tolerance = 1e-6 * surface.scale if tolerance is None else tolerance
    bound = np.empty((len(positions), 4))
    stale = np.ones(len(positions), dtype=bool)
    if points is not None:
        points = np.asarray(points, dtype=np.float64).reshape(-1, 4)
        triangle = points[:, 0]
        usable = (triangle == np.round(triangle)) & (triangle >= 0) & (triangle < len(surface.triangles))
        total = points[:, 1:].sum(axis=1)
        usable &= (np.abs(total - 1.0) < 1e-6) & (points[:, 1:].min(axis=1) >= 0)
        if usable.any():
            # rescaled only where off by more than rounding, so that kept points stay bit for bit
            scale = np.where(usable & (np.abs(total - 1.0) > 1e-15), total, 1.0)
            points = np.concatenate([points[:, :1], points[:, 1:] / scale[:, None]], axis=1)
            moved = np.linalg.norm(surface.positions(points[usable]) - positions[usable], axis=1)
            keep = np.flatnonzero(usable)[moved <= tolerance]
            bound[keep], stale[keep] = points[keep], False
    if stale.any():
        bound[stale] = surface.closest_points(positions[stale])[0]
    return bound


def evaluate_curve(surface, controls, geodesic="SHORTEST", layout="SINGLE", degree=3, cyclic=False,
                   evaluation="DIRECT", samples=64, depth=6, offset=0.0, progress=None):
    """A curve on the surface from control surface points (k, 4); `progress(fraction)` hears how
    far a long evaluation is (splines.evaluate).

    Returns (positions (K, 3) lifted by `offset` along the smooth normal, surface points (K, 4),
    control polygon positions (S, n + 1, 3) as used, with C¹ handles mirrored)."""
    controls = surface.check(controls, "control points")
    if len(controls) < 2:
        raise ManifoldError(f"control points: need at least two, got {len(controls)}")
    surface.same_component(controls)
    phi = geodesic_function(surface, geodesic)
    if evaluation not in evaluations_for(geodesic) and evaluation in splines.EVALUATIONS:
        raise ManifoldError(INTERPOLATE_NEEDS)
    segments = splines.spline_segments(surface, controls, layout, degree, cyclic)
    try:
        points = splines.evaluate(phi, segments, evaluation, samples, depth, progress)
    except ManifoldError as error:
        if geodesic == "TANGENT_PROJECTION" and "tangent projection:" in str(error):
            raise ManifoldError(TANGENT_PROJECTION_FAILED) from None
        raise
    positions = surface.positions(points)
    if offset:
        positions = positions + float(offset) * surface.normals_at(points)
    return positions, points, surface.positions(segments)
