"""Vertices where shortest paths may bend, for the exact search (exact.py): saddles (angle sum
above 2π) and boundary vertices.

A vertex reached at a new best distance becomes a pseudo-source (an event). A shortest path
leaves it only in its *shadow*: the directions at least π from the one it arrived in, on both
sides. So it sends windows only over the part of each far edge of its fan that the shadow
reaches, reaches its neighbours along the fan's edges inside the shadow, and offers the target
straight where a triangle of its fan holds it.
"""

import math

import numpy as np

from . import windows

#: Angular slack (radians) with which a direction counts as inside a vertex's shadow: sending a
#: window too wide costs time, one too narrow would lose paths.
SHADOW_SLACK = 1e-9

# columns of the event arrays: floats (distance, the direction back to the source as an angle in
# the arrival corner, the lower bound), then integers (vertex, arrival corner, parent item, search)
E_DIST, E_BACK, E_KEY = range(3)
E_VERTEX, E_CORNER, E_PARENT, E_QUERY = range(4)


def reach(search, query, vertex, distance, corner, back, parent):
    """Vertices reached in searches `query` at `distance` (arrays), arriving inside `corner`'s
    triangle with the direction back to the source at angle `back` in that corner: keep the
    improvements, and queue an event for each improved vertex where shortest paths may bend."""
    column = search.columns(vertex)
    better = distance < search.dist[query, column]
    if not better.any():
        return
    query, vertex, column, distance, corner, back, parent = (
        a[better] for a in (query, vertex, column, distance, corner, back, parent))
    if len(vertex) > 1:
        # the smallest offer per search and vertex
        order = np.lexsort((distance, column, query))
        first = np.ones(len(order), dtype=bool)
        first[1:] = (column[order[1:]] != column[order[:-1]]) | (query[order[1:]] != query[order[:-1]])
        pick = order[first]
        query, vertex, column, distance, corner, back, parent = (
            a[pick] for a in (query, vertex, column, distance, corner, back, parent))
    search.dist[query, column] = distance
    hit = np.flatnonzero(vertex == search.target_vertex[query])
    for i in hit.tolist():
        search.offer(int(query[i]), float(distance[i]), ("vertex", int(corner[i]), int(parent[i])))
    bends = search.solver.bends[vertex]
    if bends.any():
        query, vertex, distance, corner, back, parent = (
            a[bends] for a in (query, vertex, distance, corner, back, parent))
        floats = np.empty((len(vertex), 3))
        floats[:, E_DIST], floats[:, E_BACK] = distance, back
        floats[:, E_KEY] = distance if search.goal is None else (
            distance + np.linalg.norm(search.solver.vertices[vertex] - search.goal[query], axis=1))
        ints = np.empty((len(vertex), 4), dtype=np.int64)
        ints[:, E_VERTEX], ints[:, E_CORNER], ints[:, E_PARENT], ints[:, E_QUERY] = vertex, corner, parent, query
        search.push("e", floats, ints)


def emit(search, floats, ints):
    """Each event's vertex, while its distance is still the one it was reached at, sends
    windows across the far edges of its fan triangles, each over the part of the edge that
    its shadow reaches, and reaches its neighbours along the fan's edges in the shadow."""
    solver = search.solver
    vertex, query = ints[:, E_VERTEX], ints[:, E_QUERY]
    current = floats[:, E_DIST] <= search.distance(query, vertex)
    if not current.all():
        floats, ints, vertex, query = floats[current], ints[current], vertex[current], query[current]
    if not len(vertex):
        return
    ids = np.arange(search.event_count, search.event_count + len(vertex))
    search.events.append(ints)
    search.event_count += len(vertex)
    low, high = search.fan_offsets[vertex], search.fan_offsets[vertex + 1]
    counts = high - low
    owner = np.repeat(np.arange(len(vertex)), counts)
    fan = search.fan_corners[np.repeat(low - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())]
    # a target in one of the vertex's triangles is reached straight from it there
    for i in np.flatnonzero(solver.target_mark[fan // 3]).tolist():
        e = int(owner[i])
        for q, _ in search.targets_in[int(fan[i]) // 3]:
            if q == query[e]:
                gap = float(np.linalg.norm(solver.vertices[vertex[e]] - search.goal[q]))
                search.offer(q, float(floats[e, E_DIST]) + gap, ("vertex", int(fan[i]), int(-1 - ids[e])))
    start = search.corner_start[fan]
    angle = solver.corner_angle[fan]
    back = (search.corner_start[ints[:, E_CORNER]] + floats[:, E_BACK])[owner] - start
    total = solver.angle_sum[vertex][owner]
    first, last = shadow(back, total, angle, solver.boundary[vertex][owner])
    take = np.flatnonzero(first <= last)
    if not len(take):
        return
    fan, owner, first, last, angle = fan[take], owner[take], first[take], last[take], angle[take]
    sigma, source, queries = floats[owner, E_DIST], vertex[owner], query[owner]
    parent = -1 - ids[owner]
    base = fan - fan % 3
    # the far edge runs from corner k + 1 to k + 2 (the vertex, at corner k, is its third corner);
    # a ray from the vertex at angle φ from its first edge meets it |k, k + 1| sin φ / sin(φ + β)
    # from corner k + 1, β that corner's angle: the window (on the twin, from corner k + 2) is
    # the part the shadow's rays [first, last] meet
    far = base + windows.NEXT[fan % 3]
    before = base + windows.PREV[fan % 3]
    frame = search.frames[far]
    length, side = frame[:, 0], solver.edge_length[fan]
    corner_next = solver.corner_angle[far]
    near_cut = side * np.sin(first) / np.maximum(np.sin(first + corner_next), windows.TINY)
    far_cut = side * np.sin(last) / np.maximum(np.sin(last + corner_next), windows.TINY)
    lo = np.maximum(length - np.minimum(far_cut, length), 0.0)
    hi = length - np.maximum(np.minimum(near_cut, length), 0.0)
    windows.across(search, far, length, frame[:, 1], frame[:, 2], sigma, source, sigma, parent, queries, lo, hi)
    # the neighbours along the edges k → k + 1 and k + 2 → k, where the shadow holds them
    along_first, along_last = first <= SHADOW_SLACK, last >= angle - SHADOW_SLACK
    if along_first.any():
        at = np.flatnonzero(along_first)
        reach(search, queries[at], solver.corner_vertex[far[at]], sigma[at] + side[at], far[at], corner_next[at],
                    parent[at])
    if along_last.any():
        at = np.flatnonzero(along_last)
        reach(search, queries[at], solver.corner_vertex[before[at]], sigma[at] + solver.edge_length[before[at]],
                    before[at], np.zeros(len(at)), parent[at])


def shadow(back, total, angle, boundary):
    """The angles [first, last] (first > last: none) within fan corners of `angle` of their
    vertices' shadows, `back` being the direction to the source measured from each corner's first
    edge. An interior vertex of angle sum Θ: [back + π, back + Θ − π], modulo Θ (narrower than Θ,
    so at most its start and its wrapped end meet the corner); a boundary vertex (its fan running
    from one boundary edge to the other): every direction at least π from back (the hull of the
    two parts a corner may hold). Widened by the slack."""
    width = total - 2.0 * math.pi + 2.0 * SHADOW_SLACK
    low = np.mod(back + math.pi - SHADOW_SLACK, total)
    wrapped = low + width - total                     # ≥ 0: the shadow wraps past the fan's start
    meets = low <= angle
    first = np.where(wrapped >= 0.0, 0.0, np.where(meets, low, np.inf))
    last = np.minimum(np.where(meets, low + width, np.where(wrapped >= 0.0, wrapped, -np.inf)), angle)
    if boundary.any():
        below = back - math.pi + SHADOW_SLACK >= 0.0
        above = back + math.pi - SHADOW_SLACK <= angle
        first = np.where(boundary, np.where(below, 0.0, np.where(above, np.maximum(back + math.pi - SHADOW_SLACK, 0.0),
                                                                  np.inf)), first)
        last = np.where(boundary, np.where(above, angle, np.where(below, np.minimum(back - math.pi + SHADOW_SLACK, angle),
                                                                   -np.inf)), last)
    return first, last
