"""Implicit surfaces M = h⁻¹(0) (Example 11; the analytic torus of Fig. 1) as spaces of the engine.

    import numpy as np, manifolds as mf
    from manifolds import implicit
    torus = implicit.ImplicitSurface(implicit.torus(1.0, 0.25))
    curve = mf.bezier(torus.geodesic, controls, np.linspace(0, 1, 128))     # intrinsic geodesics
    curve = mf.bezier(torus.projection, controls, np.linspace(0, 1, 128))   # projected chords

functions.py: h and its gradient (sphere, ellipsoid, torus, callables, affine transforms);
expression.py: h from a user's expression; metaball.py: Blender's metaball field;
projection.py: Newton's method onto M; geodesics.py: exp (RATTLE) and log (shooting);
surface.py: the space.
"""

from .expression import compile_expression, expression
from .functions import (ImplicitFunction, ellipsoid, from_callables, sphere, torus, transformed)
from .metaball import MetaballFunction, metaball
from .surface import ImplicitSurface, surface
from .targets import ImplicitTarget

__all__ = ["ImplicitFunction", "ImplicitSurface", "ImplicitTarget", "MetaballFunction", "compile_expression", "ellipsoid",
           "expression", "from_callables", "metaball", "sphere", "surface", "torus", "transformed"]
