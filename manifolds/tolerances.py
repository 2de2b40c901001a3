"""Every numerical tolerance of the engine, named once.

Inputs come from artists' scenes (float32 in Blender), so membership is checked loosely and the
accepted points are then projected onto the manifold; results are exact to rounding.
"""

#: How far an input may be from its manifold (norm residual, orthogonality, symmetry) and still be
#: accepted. Loose enough for float32 data, tight enough to catch a wrong kind of input.
MEMBERSHIP = 1e-6

#: Angular margin (radians) to a cut locus: antipodal sphere points, rotations by π. Closer than
#: this, log is not unique and a geodesic segment is not defined.
CUT_LOCUS = 1e-6

#: Below this angle (radians) the sphere's segment weights switch to their Taylor series.
SMALL_ANGLE = 1e-4

#: Below this angle (radians) the SO(3) and SE(3) coefficients with cancelling closed forms,
#: (θ − sin θ)/θ³ and (1 − (θ/2) cot(θ/2))/θ², use their Taylor series (to θ^16, error under 1e-19
#: there); at and above it the closed forms lose at most a few units of rounding.
SERIES_ANGLE = 1.0

#: Smallest length (relative to the scale) that still counts as non-zero (sphere directions,
#: triangle areas).
SINGULAR = 1e-12

#: Largest condition number σ_max/σ_min of a matrix that counts as invertible (InvertibleMatrices,
#: the rational functions of Example 4, the closest-point projection of Example 16). Results lose
#: about log10 of it in digits.
CONDITION = 1e12

#: Largest condition number λ_max/λ_min of an SPD(n) point. The affine-invariant maps are computed
#: from Cholesky factors and singular values, whose error in the affine-invariant distance is about
#: 1e-16 · κ: at most about 1e-8 at this bound. Beyond it, rounding in the input alone moves the
#: answer by more than that, and past 1e16 the matrix is not numerically positive definite.
SPD_CONDITION = 1e8

#: Smallest gap between consecutive Aitken knots, relative to their span. Level r evaluates Φ at
#: parameters up to span / gap, which multiplies every rounding error by as much.
KNOT_SPACING = 1e-9

# -- implicit surfaces (manifolds.implicit); lengths are relative to the surface's size ------------

#: Closest-point projection onto h⁻¹(0) ends when the point is this close to the surface (|h| / |∇h|)
#: and its offset this close to normal, relative to the surface's size: a few hundred roundings.
PROJECTION = 1e-12

#: log by shooting ends when exp(x, v) lands this close to y, relative to the surface's size.
SHOOTING = 1e-11

#: The geodesic integrator's base step, in feature sizes (about the smallest radius of curvature):
#: its five extrapolated RATTLE runs take steps of this over 1 … 5, and their error is about 1e-10
#: of the feature size per feature size of length on the sphere (tests/engine/test_implicit.py).
GEODESIC_STEP = 0.4

#: Central differences of h for its gradient take steps of this times the surface's size (about
#: the cube root of the float64 epsilon, where truncation and rounding errors balance near 1e-11).
GRADIENT_STEP = 6e-6

#: Central differences of the gradient for the Hessian (used only to steer Newton's method, never
#: in a result, so its 1e-7 error only slows convergence).
HESSIAN_STEP = 1e-4

#: A gradient smaller than this times h's value scale per unit of the surface's size is ∇h = 0:
#: a singular point, where h⁻¹(0) need not be a smooth surface.
SINGULAR_GRADIENT = 1e-10
