"""Diffusion tensors as ellipsoids (Fig. 3, Examples 4 and 18).

A tensor x of SPD(3) is drawn as the ellipsoid x · (unit ball): its axes are x's eigenvectors, of
half-lengths its eigenvalues. An object's 3×3 transform a = R S (a rotation times a scale, as
Blender's matrix_world without translation) maps the unit ball to the ellipsoid of the tensor
(a aᵀ)^{1/2} = R S Rᵀ. Curves of tensors come from the affine-invariant geodesic (Example 18) or
the rational function x((1 − t) y + t x)⁻¹ y of Example 4 (the matrix harmonic mean), by
Bézier or Aitken evaluation; the ellipsoid centres follow the same curve in R³.
"""

import numpy as np

from .decasteljau import aitken, bezier
from .errors import ManifoldError, as_float_array, check_trailing_shape, fail_where
from .euclidean import Euclidean
from .spd import SPD, InvertibleMatrices

_SPD3, _GL3, _R3 = SPD(3), InvertibleMatrices(3), Euclidean(3)
SEGMENTS = ("GEODESIC", "RATIONAL")
EVALUATIONS = ("BEZIER", "INTERPOLATE")


def tensors_of_maps(a, name="ellipsoid transforms"):
    """Tensors (a aᵀ)^{1/2} = U Σ Uᵀ (a = U Σ Vᵀ) of linear maps (..., 3, 3): the SPD matrix whose
    ellipsoid is the image of the unit ball. Singular maps (a flat scale) are refused."""
    a = as_float_array(a, name)
    check_trailing_shape(a, (3, 3), name, "3×3 linear maps")
    u, sigma, _ = np.linalg.svd(a)
    fail_where(~(sigma[..., -1] > 1e-12 * sigma[..., 0]), name, "a scale of 0 along some axis: a flat "
               "ellipsoid is no tensor", sigma[..., -1])
    return _SPD3.check((u * sigma[..., None, :]) @ np.swapaxes(u, -1, -2), name)


def ellipsoid_maps(x):
    """Linear maps (..., 3, 3) = eigenvectors (a rotation, det +1) × diag(eigenvalues) taking the
    unit ball to the tensors' ellipsoids."""
    values, vectors = np.linalg.eigh(x)
    vectors = vectors * np.where(np.linalg.det(vectors) < 0, -1.0, 1.0)[..., None, None]
    return vectors * values[..., None, :]


def fractional_anisotropy(x):
    """FA = sqrt(3/2) |λ − mean λ| / |λ| of the eigenvalues λ: 0 for a sphere, towards 1 for a
    needle (Basser and Pierpaoli 1996)."""
    values = np.linalg.eigvalsh(x)
    spread = values - values.mean(axis=-1, keepdims=True)
    return np.sqrt(1.5) * np.linalg.norm(spread, axis=-1) / np.linalg.norm(values, axis=-1)


def basic_function(segment):
    if segment not in SEGMENTS:
        raise ManifoldError(f"segment: expected one of {', '.join(SEGMENTS)}, got {segment!r}")
    return _SPD3.geodesic if segment == "GEODESIC" else _GL3.rational


def tensor_curve(tensors, centres, count, segment="GEODESIC", evaluation="BEZIER"):
    """`count` tensors (count, 3, 3) and centres (count, 3) along the curve through (Aitken) or
    of (Bézier) control tensors (n+1, 3, 3) at control centres (n+1, 3), at evenly spaced t."""
    if evaluation not in EVALUATIONS:
        raise ManifoldError(f"evaluation: expected one of {', '.join(EVALUATIONS)}, got {evaluation!r}")
    tensors = _SPD3.check(tensors, "control tensors")
    centres = _R3.check(centres, "control centres")
    if tensors.ndim != 3 or len(tensors) < 2 or centres.shape != (len(tensors), 3):
        raise ManifoldError(f"control tensors: need two or more (n, 3, 3) with centres (n, 3), got shapes "
                            f"{tensors.shape} and {centres.shape}")
    t = np.linspace(0.0, 1.0, int(count))
    method = bezier if evaluation == "BEZIER" else aitken
    curve = method(basic_function(segment), tensors, t)
    # Aitken extrapolates Φ beyond [0, 1], where the rational form may leave SPD(3)
    curve = _SPD3.check(0.5 * (curve + np.swapaxes(curve, -1, -2)), f"{segment.lower()} curve of tensors")
    return curve, method(_R3.geodesic, centres, t)


def read_field(path):
    """A tensor field (N, 3, 3) from a .npy file, each checked to be SPD (symmetrised within the
    membership tolerance); errors name the file and the first bad tensor."""
    try:
        field = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise ManifoldError(f"tensor field {path}: cannot be read as a .npy array ({error})") from None
    name = f"tensor field {path}"
    field = as_float_array(field, name)
    if field.ndim != 3 or field.shape[1:] != (3, 3) or len(field) == 0:
        raise ManifoldError(f"{name}: expected an N × 3 × 3 array of tensors, got shape {field.shape}")
    return _SPD3.check(field, name)


def chosen(field, indices, name="tensor indices"):
    """field[indices], with indices checked against the field's size."""
    indices = np.asarray(indices)
    if indices.ndim != 1 or len(indices) < 2 or not np.issubdtype(indices.dtype, np.integer):
        raise ManifoldError(f"{name}: choose two or more tensors by their index, got {indices.tolist()}")
    fail_where((indices < 0) | (indices >= len(field)), name, f"must lie in 0 … {len(field) - 1}", indices)
    return field[indices]


def unit_sphere(rings=8, segments=16):
    """A UV sphere of radius 1: vertices (2 + (rings − 1) · segments, 3), the poles first, and its
    faces as a list of index arrays (triangles at the poles, quads between)."""
    rings, segments = max(int(rings), 2), max(int(segments), 3)
    polar = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    around = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([np.outer(np.sin(polar), np.cos(around)), np.outer(np.sin(polar), np.sin(around)),
                     np.repeat(np.cos(polar)[:, None], segments, axis=1)], axis=-1).reshape(-1, 3)
    vertices = np.concatenate([[[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]], ring])
    index = 2 + np.arange((rings - 1) * segments).reshape(rings - 1, segments)
    following = np.roll(index, -1, axis=1)
    faces = [np.array([0, index[0, j], following[0, j]]) for j in range(segments)]
    faces += [np.array([index[i, j], index[i + 1, j], following[i + 1, j], following[i, j]])
              for i in range(rings - 2) for j in range(segments)]
    faces += [np.array([1, following[-1, j], index[-1, j]]) for j in range(segments)]
    return vertices, faces


def ellipsoid_mesh(tensors, centres, size=1.0, rings=8, segments=16):
    """One mesh of the tensors' ellipsoids: vertices (N · V, 3) = centre + size · x u over the unit
    sphere's u, faces for each, and each vertex's fractional anisotropy (N · V,)."""
    sphere, faces = unit_sphere(rings, segments)
    maps = size * ellipsoid_maps(tensors)
    vertices = centres[:, None, :] + np.einsum("kij,vj->kvi", maps, sphere)
    count = len(sphere)
    all_faces = [face + k * count for k in range(len(tensors)) for face in faces]
    anisotropy = np.repeat(fractional_anisotropy(tensors), count)
    return vertices.reshape(-1, 3), all_faces, anisotropy
