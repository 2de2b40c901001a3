"""Canal, ruled and developable surfaces from de Casteljau curves on product spaces
(Examples 20 and 21). The builders only sweep evaluated controls: the curves themselves come from
`bezier` on R³ × R+ × S² (canal) or R³ × S² (ruled) like any other.

Grids come back as vertex arrays (T, S, 3) over the curve parameter t (rows) and the cross-section
parameter s (columns), with `grid_faces` to index them as quads.
"""

import numpy as np

from .decasteljau import bezier
from .errors import ManifoldError, as_float_array, fail_where
from .euclidean import Euclidean, PositiveReals
from .product import Product
from .sphere import Sphere

CANAL = Product(Euclidean(3), PositiveReals(), Sphere(2))
RULED = Product(Euclidean(3), Sphere(2))


def _unit(v, name):
    length = np.linalg.norm(v, axis=-1)
    fail_where(~(length > 1e-12), name, "a zero vector has no direction")
    return v / length[..., None]


def spine_tangents(points):
    """Default plane normals n_i for canal control points: the direction of the control polygon
    at each point (central differences inside, the end edges at the ends)."""
    points = as_float_array(points, "spine points")
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 2:
        raise ManifoldError(f"spine points: expected shape (k ≥ 2, 3), got {points.shape}")
    ahead = np.concatenate([points[1:], points[-1:]])
    behind = np.concatenate([points[:1], points[:-1]])
    return _unit(ahead - behind, "spine tangents (repeated spine points)")


def canal_controls(centres, radii, normals=None):
    """Control points (k, 7) on R³ × R+ × S² from centres (k, 3), radii (k,) or one radius, and
    plane normals (k, 3) (default: spine_tangents)."""
    centres = as_float_array(centres, "centres")
    radii = np.broadcast_to(as_float_array(radii, "radii"), (len(centres),))
    fail_where(~(radii > 0), "radii", "a canal surface needs radii > 0", radii)
    normals = spine_tangents(centres) if normals is None else _unit(as_float_array(normals, "normals"), "normals")
    return CANAL.join([centres, radii, normals])


def transported_frames(normals, first=None):
    """Unit vectors u_j ⟂ n_j (T, 3) carried along the normals by the minimal rotation between
    consecutive ones (discrete parallel transport on S²): the circle frame does not twist."""
    normals = _unit(as_float_array(normals, "normals"), "normals")
    if first is None:
        axis = np.eye(3)[int(np.argmin(np.abs(normals[0])))]
        first = axis
    u = np.empty_like(normals)
    u[0] = _unit(first - (first @ normals[0]) * normals[0], "first frame vector")
    for j in range(1, len(normals)):
        u[j] = _minimal_rotation(normals[j - 1], normals[j], u[j - 1])
        u[j] = u[j] - (u[j] @ normals[j]) * normals[j]
        u[j] /= np.linalg.norm(u[j])
    return u


def _minimal_rotation(a, b, v):
    """v rotated by the smallest rotation taking unit a to unit b (by two reflections)."""
    m = a + b
    mm = m @ m
    if mm < 1e-24:                       # a and b opposite: any half-turn about a ⟂ axis
        return -v + 2 * (v @ a) * a
    w = v - 2 * (v @ m) / mm * m          # reflect through the plane ⟂ (a + b): a ↦ −b
    return w - 2 * (w @ b) * b            # reflect through the plane ⟂ b: −b ↦ b


def canal_surface(controls, samples=64, sides=32, phi=None):
    """The canal surface of control points (k, 7) on R³ × R+ × S² (Example 20).

    Returns (vertices (samples, sides, 3), the evaluated curve (samples, 7), frames (samples, 3)).
    phi defaults to the product of the factors' geodesics."""
    phi = CANAL.geodesic if phi is None else phi
    curve = bezier(phi, controls, np.linspace(0.0, 1.0, int(samples)))
    centres, radii, normals = CANAL.split(curve)
    vertices, u = _sweep_circles(centres, radii, normals, sides)
    return vertices, curve, u


def _sweep_circles(centres, radii, normals, sides):
    """Circles of the given centres, radii and plane normals, with transported frames."""
    u = transported_frames(normals)
    w = np.cross(normals, u)
    s = np.linspace(0.0, 2 * np.pi, int(sides), endpoint=False)
    ring = np.cos(s)[None, :, None] * u[:, None, :] + np.sin(s)[None, :, None] * w[:, None, :]
    return centres[:, None, :] + radii[:, None, None] * ring, u


def canal_along(points, radius, sides=32):
    """A tube of `radius` (one number or one per point) around an evaluated curve (k, 3): the
    circles lie in the planes normal to the polyline and their frame is transported along it.
    Returns vertices (k, sides, 3). For spines that come from other curve tools."""
    points = as_float_array(points, "spine points")
    radii = np.broadcast_to(as_float_array(radius, "radius"), (len(points),))
    fail_where(~(radii > 0), "radius", "a canal surface needs radii > 0", radii)
    return _sweep_circles(points, radii, spine_tangents(points), sides)[0]


def ruled_surface(controls, samples=64, s_range=(-1.0, 1.0), rulings=2, phi=None):
    """x(s, t) = m(t) + s v(t) for control points (k, 6) on R³ × S² (Example 21).
    Returns vertices (samples, rulings, 3) and the evaluated curve (samples, 6)."""
    phi = RULED.geodesic if phi is None else phi
    curve = bezier(phi, controls, np.linspace(0.0, 1.0, int(samples)))
    m, v = RULED.split(curve)
    s = np.linspace(s_range[0], s_range[1], int(rulings))
    return m[:, None, :] + s[None, :, None] * v[:, None, :], curve


def _velocity(phi, controls, t, step=1e-6):
    """d/dt of the Bézier curve at each t, by central differences of width 2·step (one-sided at
    the ends of [0, 1])."""
    ahead, behind = np.minimum(t + step, 1.0), np.maximum(t - step, 0.0)
    return (bezier(phi, controls, ahead) - bezier(phi, controls, behind)) / (ahead - behind)[:, None]


def tangent_developable(points, samples=64, s_range=(0.0, 1.0), rulings=2, phi=None):
    """The tangent developable x(s, t) = m(t) + s m′(t)/|m′(t)| of the Bézier curve of `points`
    (k, 3) in R³ (or on any R³ basic function `phi`). Returns vertices (samples, rulings, 3) and
    the rulings' directions (samples, 3)."""
    phi = Euclidean(3).geodesic if phi is None else phi
    t = np.linspace(0.0, 1.0, int(samples))
    m = bezier(phi, points, t)
    v = _unit(_velocity(phi, points, t), "curve velocity (a control point repeated at an end?)")
    s = np.linspace(s_range[0], s_range[1], int(rulings))
    return m[:, None, :] + s[None, :, None] * v[:, None, :], v


def developability(controls, samples=256, phi=None):
    """The panel's read-out for a ruled surface of control points (k, 6) on R³ × S²: the largest
    |det(m′, v, v′)| over the curve, 0 exactly when the surface is developable."""
    phi = RULED.geodesic if phi is None else phi
    t = np.linspace(0.0, 1.0, int(samples))
    _, v = RULED.split(bezier(phi, controls, t))
    m_t, v_t = RULED.split(_velocity(phi, controls, t))
    across = np.linalg.norm(np.cross(m_t, v), axis=1)
    fail_where(across <= 1e-9 * np.maximum(np.linalg.norm(m_t, axis=1), 1e-300), "rulings at t",
               "v is parallel to the curve's tangent m′ there: the ruled surface is singular and its "
               "developability undefined", across)
    return float(np.max(np.abs(np.einsum("ij,ij->i", m_t, np.cross(v, v_t)))))


def tangent_developability(points, samples=256, phi=None, step=1e-4):
    """The read-out of developability() for the tangent developable of `points` (k, 3): it is a
    developable surface, so this measures only the discretisation (near 0)."""
    phi = Euclidean(3).geodesic if phi is None else phi
    t = np.linspace(step, 1.0 - step, int(samples))
    m_t = _velocity(phi, points, t)
    v = _unit(m_t, "curve velocity")
    v_t = (_unit(_velocity(phi, points, t + step), "curve velocity")
           - _unit(_velocity(phi, points, t - step), "curve velocity")) / (2 * step)
    return float(np.max(np.abs(np.einsum("ij,ij->i", m_t, np.cross(v, v_t)))))


def ruled_gaussian_curvature(m_t, v, v_t, s):
    """Gaussian curvature of m(t) + s v(t) (unit v) at ruling parameter s, from the first
    derivatives: K = −det(m′, v, v′)² / (EG − F²)²."""
    x_s = v
    x_t = m_t + s * v_t
    e, f, g = np.sum(x_s * x_s, -1), np.sum(x_s * x_t, -1), np.sum(x_t * x_t, -1)
    triple = np.einsum("...i,...i->...", m_t, np.cross(v, v_t))
    return -triple ** 2 / (e * g - f * f) ** 2


def grid_faces(rows, columns, closed_columns=False):
    """Quad faces (F, 4) over a (rows, columns) vertex grid flattened row by row; with
    `closed_columns` the last column joins the first (a tube)."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(columns if closed_columns else columns - 1), indexing="ij")
    r, c = r.ravel(), c.ravel()
    c1 = (c + 1) % columns
    return np.stack([r * columns + c, r * columns + c1, (r + 1) * columns + c1, (r + 1) * columns + c], axis=1)


def tube_caps(rows, columns):
    """The two end faces of a closed tube grid, as vertex index arrays facing outwards."""
    return np.arange(columns)[::-1], (rows - 1) * columns + np.arange(columns)


def grid_uvs(rows, columns, closed_columns=False):
    """Per-face-corner UVs (F, 4, 2) for grid_faces: u around the columns, v along the rows."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(columns if closed_columns else columns - 1), indexing="ij")
    r, c = r.ravel(), c.ravel()
    span = columns if closed_columns else columns - 1
    u0, u1 = c / span, (c + 1) / span
    v0, v1 = r / (rows - 1), (r + 1) / (rows - 1)
    return np.stack([np.stack([u0, v0], 1), np.stack([u1, v0], 1), np.stack([u1, v1], 1), np.stack([u0, v1], 1)], axis=1)
