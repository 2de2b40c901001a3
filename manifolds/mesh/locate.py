"""Closest points on a triangle mesh: a uniform grid over triangle bounding boxes, and the
closest point on many triangles at once."""

import numpy as np


def closest_on_triangles(point, a, b, c):
    """Closest points to `point` (3,) on triangles (a, b, c) each (k, 3): returns barycentric
    coordinates (k, 3) and squared distances (k,). Degenerate triangles fall back to their edges."""
    ab, ac, ap = b - a, c - a, point - a
    d00, d01, d11 = np.sum(ab * ab, 1), np.sum(ab * ac, 1), np.sum(ac * ac, 1)
    d20, d21 = np.sum(ap * ab, 1), np.sum(ap * ac, 1)
    denominator = d00 * d11 - d01 * d01
    ok = denominator > 1e-14 * np.maximum(d00 * d11, np.finfo(float).tiny)
    safe = np.where(ok, denominator, 1.0)
    v = (d11 * d20 - d01 * d21) / safe
    w = (d00 * d21 - d01 * d20) / safe
    bary = np.stack([1 - v - w, v, w], axis=1)
    inside = ok & (bary.min(axis=1) >= 0)
    best = np.where(inside[:, None], bary, np.nan)
    best_d = np.where(inside, np.sum((a + v[:, None] * ab + w[:, None] * ac - point) ** 2, 1), np.inf)
    for i, j in ((0, 1), (1, 2), (2, 0)):
        p, q = (a, b, c)[i], (a, b, c)[j]
        edge = q - p
        length2 = np.sum(edge * edge, 1)
        s = np.clip(np.sum((point - p) * edge, 1) / np.where(length2 > 0, length2, 1.0), 0.0, 1.0)
        d = np.sum((p + s[:, None] * edge - point) ** 2, 1)
        better = d < best_d
        if np.any(better):
            edge_bary = np.zeros((len(a), 3))
            edge_bary[:, i], edge_bary[:, j] = 1 - s, s
            best = np.where(better[:, None], edge_bary, best)
            best_d = np.where(better, d, best_d)
    return best, best_d


def closest_near_vertices(point, vertices, triangles, used, longest_edge):
    """(triangle, barycentric (3,), distance) of the closest surface point to `point` (3,)
    without a grid. The nearest vertex of a face (`used`) bounds the distance d; the closest
    point lies within the longest edge of each corner of its triangle, so that triangle has a
    corner within d + longest_edge, and only triangles with such a corner are solved exactly."""
    point = np.asarray(point, dtype=np.float64)
    gap = np.where(used, np.sqrt(np.sum((vertices - point) ** 2, axis=1)), np.inf)
    reach = gap.min() + longest_edge
    near = gap <= reach + 1e-12 * reach
    candidates = np.flatnonzero(near[triangles].any(axis=1))
    corners = vertices[triangles[candidates]]
    bary, d2 = closest_on_triangles(point, corners[:, 0], corners[:, 1], corners[:, 2])
    i = int(np.argmin(d2))
    return int(candidates[i]), bary[i], float(np.sqrt(d2[i]))


class TriangleGrid:
    """Triangles bucketed by the grid cells their bounding boxes touch."""

    def __init__(self, vertices, triangles, cell=None):
        self.vertices, self.triangles = vertices, triangles
        corners = vertices[triangles]                       # (T, 3, 3)
        low, high = corners.min(axis=1), corners.max(axis=1)
        self.origin = vertices.min(axis=0)
        extent = np.maximum(vertices.max(axis=0) - self.origin, 1e-300)
        if cell is None:
            # about two triangles across a cell, and never more than ~2 million cells
            typical = np.median(np.max(high - low, axis=1)) if len(triangles) else 1.0
            cell = max(2.0 * typical, float(np.max(extent)) / 128.0, float(np.prod(extent) / 2e6) ** (1 / 3))
        self.cell = float(cell) if cell > 0 else 1.0
        self.shape = np.maximum(np.ceil(extent / self.cell).astype(np.int64), 1)
        first = self._cell(low)
        last = self._cell(high)
        span = last - first + 1
        counts = np.prod(span, axis=1)
        owner = np.repeat(np.arange(len(triangles)), counts)
        local = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
        sx, sy = span[owner, 0], span[owner, 1]
        ix = first[owner, 0] + local % sx
        iy = first[owner, 1] + (local // sx) % sy
        iz = first[owner, 2] + local // (sx * sy)
        key = self._key(np.stack([ix, iy, iz], axis=1))
        order = np.argsort(key, kind="stable")
        self.sorted_keys, self.sorted_triangles = key[order], owner[order]

    def _cell(self, points):
        return np.clip(np.floor((points - self.origin) / self.cell).astype(np.int64), 0, self.shape - 1)

    def _key(self, index):
        return (index[:, 0] * self.shape[1] + index[:, 1]) * self.shape[2] + index[:, 2]

    def _candidates(self, centre, ring):
        offsets = np.arange(-ring, ring + 1)
        block = np.stack(np.meshgrid(offsets, offsets, offsets, indexing="ij"), axis=-1).reshape(-1, 3)
        if ring > 0:
            block = block[np.abs(block).max(axis=1) == ring]  # only the new shell
        cells = centre + block
        cells = cells[np.all((cells >= 0) & (cells < self.shape), axis=1)]
        keys = self._key(cells)
        left = np.searchsorted(self.sorted_keys, keys, "left")
        right = np.searchsorted(self.sorted_keys, keys, "right")
        if len(keys) == 0:
            return np.empty(0, dtype=np.int64)
        pieces = [self.sorted_triangles[l:r] for l, r in zip(left, right) if r > l]
        return np.unique(np.concatenate(pieces)) if pieces else np.empty(0, dtype=np.int64)

    def closest(self, point):
        """(triangle, barycentric (3,), distance) of the closest surface point to `point` (3,)."""
        point = np.asarray(point, dtype=np.float64)
        centre = self._cell(point[None])[0]
        cell_low = self.origin + centre * self.cell
        gap = float(np.linalg.norm(np.maximum(0.0, np.maximum(cell_low - point, point - cell_low - self.cell))))
        best = (None, None, np.inf)
        max_ring = int(self.shape.max())
        seen = np.zeros(0, dtype=np.int64)
        ring = 0
        while ring <= max_ring:
            candidates = np.setdiff1d(self._candidates(centre, ring), seen, assume_unique=True)
            if len(candidates):
                seen = np.union1d(seen, candidates)
                corners = self.vertices[self.triangles[candidates]]
                bary, d2 = closest_on_triangles(point, corners[:, 0], corners[:, 1], corners[:, 2])
                i = int(np.argmin(d2))
                if d2[i] < best[2] ** 2:
                    best = (int(candidates[i]), bary[i], float(np.sqrt(d2[i])))
            # unseen triangles lie outside the examined cells: at least ring * cell from the centre
            # cell, so at least ring * cell − gap from the point
            if best[0] is not None and best[2] <= ring * self.cell - gap:
                break
            ring += 1
        return best


def line_hits(origin, direction, a, b, c):
    """Möller–Trumbore: parameters s (k,) where the line origin + s·direction meets each
    triangle (a, b, c) (k, 3), with barycentrics (k, 3); NaN where it misses or is parallel."""
    e1, e2 = b - a, c - a
    p = np.cross(direction, e2)
    det = np.sum(e1 * p, axis=1)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * np.linalg.norm(direction)
    ok = np.abs(det) > 1e-14 * np.maximum(scale, np.finfo(float).tiny)
    inverse = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    t = origin - a
    u = np.sum(t * p, axis=1) * inverse
    q = np.cross(t, e1)
    v = np.sum(direction * q, axis=1) * inverse
    s = np.sum(e2 * q, axis=1) * inverse
    slack = 1e-12
    inside = ok & (u >= -slack) & (v >= -slack) & (u + v <= 1 + slack)
    bary = np.clip(np.stack([1 - u - v, u, v], axis=1), 0.0, None)
    bary /= np.maximum(bary.sum(axis=1, keepdims=True), np.finfo(float).tiny)
    return np.where(inside, s, np.nan), bary


def _segment_cells(grid, start, end):
    low, high = np.minimum(start, end), np.maximum(start, end)
    first, last = grid._cell(low[None])[0], grid._cell(high[None])[0]
    axes = [np.arange(f, l + 1) for f, l in zip(first, last)]
    cells = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    keys = grid._key(cells)
    left = np.searchsorted(grid.sorted_keys, keys, "left")
    right = np.searchsorted(grid.sorted_keys, keys, "right")
    pieces = [grid.sorted_triangles[l:r] for l, r in zip(left, right) if r > l]
    return np.unique(np.concatenate(pieces)) if pieces else np.empty(0, dtype=np.int64)


def nearest_hit_on_line(grid, point, direction, reach):
    """The surface point where the line point + s·direction (|s| ≤ reach) meets the mesh with the
    smallest |s|: (triangle, barycentric (3,), s), or None."""
    candidates = _segment_cells(grid, point - reach * direction, point + reach * direction)
    if len(candidates) == 0:
        return None
    corners = grid.vertices[grid.triangles[candidates]]
    s, bary = line_hits(point, direction, corners[:, 0], corners[:, 1], corners[:, 2])
    s = np.where(np.abs(s) <= reach, s, np.nan)
    if np.all(np.isnan(s)):
        return None
    i = int(np.nanargmin(np.abs(s)))
    return int(candidates[i]), bary[i], float(s[i])
