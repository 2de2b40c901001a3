"""Manifold Bézier's engine: the de Casteljau algorithm on manifolds (Nava-Yazdani and Polthier,
CAGD 2013), in pure numpy. Knows nothing of Blender.

    import numpy as np, manifolds
    s2 = manifolds.Sphere(2)
    curve = manifolds.bezier(s2.geodesic, controls, np.linspace(0, 1, 100))
"""

from . import tolerances
from .basic import BasicFunction, blend, conjugate, dynamical
from .decasteljau import (aitken, ambient_curve, bernstein_basis, bezier, c1_segments, composite,
                          lagrange_basis, polygon, reflect_handle, subdivide, trace_by_subdivision)
from .errors import Interrupted, ManifoldError
from .euclidean import Euclidean, PositiveReals
from .product import Product
from .rigid import RigidMotions
from .rotations import Rotations, closest_rotation, continuous_signs, from_quaternions, to_quaternions
from .space import Space
from .spd import SPD, InvertibleMatrices
from .sphere import Sphere
from . import motions, nets, splines, tensors

__all__ = [
    "BasicFunction", "blend", "conjugate", "dynamical", "aitken", "ambient_curve", "bernstein_basis", "bezier",
    "c1_segments", "composite", "lagrange_basis", "polygon", "reflect_handle", "subdivide", "trace_by_subdivision",
    "closest_rotation", "continuous_signs", "from_quaternions", "to_quaternions",
    "Interrupted", "ManifoldError", "Euclidean", "PositiveReals", "Product", "RigidMotions", "Rotations", "Space",
    "SPD", "InvertibleMatrices", "Sphere", "motions", "nets", "splines", "tensors", "tolerances",
]
