"""Figure 3: diffusion tensors as ellipsoids (Example 18): four tensors of SPD(3) and the Bézier
curve the de Casteljau algorithm draws between them with the affine-invariant geodesics."""

import numpy as np

from .. import manifolds
from . import stage

GIVEN, INTERPOLATED = (0.2, 0.45, 0.8), (0.95, 0.65, 0.2)


def control_tensors():
    """Four tensors: axis-aligned shapes turned by small rotations."""
    shapes = [np.diag(d) for d in ((1.2, 0.3, 0.3), (0.35, 1.0, 0.35), (0.8, 0.8, 0.2), (0.3, 0.3, 1.1))]
    turns = [manifolds.Rotations().exp(np.eye(3), manifolds.linalg.hat(w))
             for w in ((0.0, 0.0, 0.3), (0.4, 0.0, 0.0), (0.0, 0.5, 0.2), (0.2, 0.3, 0.0))]
    return np.stack([q @ a @ q.T for q, a in zip(turns, shapes)])


def ellipsoid(name, tensor, location, rgb):
    """The tensor as an ellipsoid: a unit sphere mapped by its eigenvectors scaled by its
    eigenvalues (a rotation, so the sphere's orientation is kept)."""
    values, vectors = np.linalg.eigh(tensor)
    if np.linalg.det(vectors) < 0:
        vectors[:, 0] *= -1
    sphere = stage.marker(name, (0.0, 0.0, 0.0), 0.5, rgb)
    return stage.place(sphere, location, vectors @ np.diag(values))


def figure_3(count=9):
    """The control tensors above, the curve's `count` samples below."""
    controls = control_tensors()
    samples = manifolds.bezier(manifolds.SPD(3).geodesic, controls, np.linspace(0.0, 1.0, count))
    spacing = 1.15
    for row, (label, tensors, rgb) in enumerate((("Control tensor", controls, GIVEN),
                                                 ("Curve tensor", samples, INTERPOLATED))):
        offsets = np.linspace(-(count - 1) / 2, (count - 1) / 2, len(tensors)) * spacing
        for k, (tensor, x) in enumerate(zip(tensors, offsets)):
            ellipsoid(f"{label} {k}", tensor, (x, 0.0, 1.35 * (1 - row)), rgb)
    stage.camera((0.0, -13.0, 2.2), target=(0.0, 0.0, 0.65), lens=42)
