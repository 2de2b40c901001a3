"""Test meshes of different character, built with numpy (seeded where random)."""

import numpy as np


def icosphere(subdivisions=2, radius=1.0):
    t = (1 + 5 ** 0.5) / 2
    vertices = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
                (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
             (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    vertices = [np.array(v, float) / np.linalg.norm(v) for v in vertices]
    for _ in range(subdivisions):
        midpoint = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                midpoint[key] = len(vertices) - 1
            return midpoint[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return radius * np.array(vertices), np.array(faces)


def torus(major=24, minor=12, big=1.0, small=0.4):
    u, v = np.meshgrid(np.arange(major), np.arange(minor), indexing="ij")
    a, b = 2 * np.pi * u / major, 2 * np.pi * v / minor
    vertices = np.stack([(big + small * np.cos(b)) * np.cos(a), (big + small * np.cos(b)) * np.sin(a),
                         small * np.sin(b)], axis=-1).reshape(-1, 3)
    index = lambda i, j: (i % major) * minor + (j % minor)
    quads = [(index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1))
             for i in range(major) for j in range(minor)]
    return vertices, np.array(quads)


def bumpy_patch(n=16, seed=3):
    """An open, curved grid with a boundary: heights from a few seeded bumps."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(-1, 1, n + 1), np.linspace(-1, 1, n + 1), indexing="ij")
    z = np.zeros_like(x)
    for cx, cy, h in rng.uniform(-1, 1, size=(5, 3)):
        z += 0.35 * h * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / 0.15)
    vertices = np.stack([x, y, z], axis=-1).reshape(-1, 3)
    index = lambda i, j: i * (n + 1) + j
    triangles = []
    for i in range(n):
        for j in range(n):
            triangles += [(index(i, j), index(i + 1, j), index(i + 1, j + 1)),
                          (index(i, j), index(i + 1, j + 1), index(i, j + 1))]
    return vertices, np.array(triangles)


def noisy(vertices, amount, seed=11):
    rng = np.random.default_rng(seed)
    return vertices + amount * rng.normal(size=vertices.shape)
