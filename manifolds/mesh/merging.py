"""The pieces of one old face, after a cut split its triangles, merged back into polygons: as few
as the cut allows, each a simple polygon.

Two pieces merge across an edge they share unless the edge lies on the cut. A merge is kept only
where the result is again a simple polygon (one boundary loop, no vertex twice) with no straight
corner: so a cut that ends inside a face leaves an extra edge from its end rather than a polygon
with a slit, a cut that goes round inside a single face leaves its inside as polygons of their
own, and a face the cut only touches at an edge comes back in two pieces that meet at the new
vertex on that edge (a polygon with the vertex as a straight corner would tessellate into a
triangle of no area). Nor does a merge make a polygon of more than MAX_CORNERS corners: along a
dense curve (many samples in one face) the long, nearly straight chains of such a polygon
tessellate, in Blender's float32, into triangles that fold over.
"""

#: The most corners a merged polygon has.
MAX_CORNERS = 24


def merge(atoms, on_cut, straight=None):
    """Polygons (lists of vertices, in the atoms' winding) from atoms (triangles as vertex
    triples, consistently wound, sharing edges by vertices), merged across every shared edge
    for which `on_cut(u, v)` is False while they stay simple and, given `straight(u, v, w)`,
    have no straight corner (v between u and w on one line: Blender's tessellation would clip it
    as a triangle of no area, and the line's two sides would then share an edge). Returns (the
    polygons, for each the indices of the atoms it is made of)."""
    left = {}
    for i, atom in enumerate(atoms):
        for k in range(3):
            left[(atom[k], atom[(k + 1) % 3])] = i
    shared = [(u, v) for (u, v) in left if u < v and (v, u) in left and not on_cut(u, v)]
    parent = list(range(len(atoms)))
    loops = {i: list(atom) for i, atom in enumerate(atoms)}

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    merged = True
    while merged:
        merged = False
        for u, v in shared:
            a, b = root(left[(u, v)]), root(left[(v, u)])
            if a == b:
                continue
            joined = _join(loops[a], loops[b], u, v, on_cut, straight)
            if joined is None:
                continue
            parent[b] = a
            loops[a] = joined
            del loops[b]
            merged = True
    members = {}
    for i in range(len(atoms)):
        members.setdefault(root(i), []).append(i)
    order = sorted(loops)
    return [loops[r] for r in order], [members[r] for r in order]


def _join(first, second, u, v, on_cut, straight=None):
    """The loop of two simple polygons joined across their shared edge u → v (of `first`; v → u
    of `second`), the other edges they share dissolved with it; None where the result is not
    simple, would dissolve an edge of the cut, or has a straight corner."""
    i = first.index(u)
    path = first[i + 1:] + first[:i + 1]               # v … u
    j = second.index(u)
    rest = second[j:] + second[:j]                      # u … v
    loop = path + rest[1:-1]
    changed = True
    while changed and len(loop) >= 3:
        changed = False
        n = len(loop)
        for k in range(n):
            if loop[(k - 1) % n] == loop[(k + 1) % n]:  # a spike x, y, x: the edge x–y was shared
                x, y = loop[(k - 1) % n], loop[k]
                if on_cut(x, y):
                    return None
                del loop[k]
                del loop[k % len(loop) if k < len(loop) else 0]
                changed = True
                break
    if len(loop) < 3 or len(loop) > MAX_CORNERS or len(set(loop)) != len(loop):
        return None
    if straight is not None:
        n = len(loop)
        if any(straight(loop[k - 1], loop[k], loop[(k + 1) % n]) for k in range(n)):
            return None
    return loop
