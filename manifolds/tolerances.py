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

#: Below this angle (radians) the closed forms switch to their Taylor series (sin θ / θ and kin).
SMALL_ANGLE = 1e-4

#: Smallest |det| (relative to the matrix scale) that still counts as invertible.
SINGULAR = 1e-12
