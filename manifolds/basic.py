"""Basic functions Φ_t(x, y) (Definition 1) and the ways to build new ones from old.

A basic function is called as ``phi(x, y, t)`` with ``x, y`` of shape ``(..., *space.point_shape)``
and ``t`` broadcastable to the batch shape ``...``; it returns points of the same shape as ``x``.
"""


class BasicFunction:
    """A segment map Φ on a space.

    Attributes: ``space`` (where the points live), ``name``, ``symmetric`` (Φ_t(x, y) = Φ_{1-t}(y, x),
    the condition under which reversing the control points keeps the curve *and* its
    parametrisation), and for a dynamical Φ (Definition 6) the pair ``f`` (f(x, v) ∈ M) and
    ``g`` (g(x, y) = Φ̇_0(x, y) ∈ T_x M).
    """

    def __init__(self, segment, space, name, *, symmetric=False, f=None, g=None):
        self._segment = segment
        self.space = space
        self.name = name
        self.symmetric = symmetric
        self.f = f
        self.g = g

    @property
    def dynamical(self):
        return self.f is not None and self.g is not None

    def __call__(self, x, y, t):
        return self._segment(x, y, t)

    def __repr__(self):
        return f"<BasicFunction {self.name} on {self.space.name}>"


def dynamical(f, g, space, name, *, symmetric=False):
    """Φ_t(x, y) = f(x, t g(x, y)) (Definition 6)."""

    def segment(x, y, t):
        return f(x, space.expand(t) * g(x, y))

    return BasicFunction(segment, space, name, symmetric=symmetric, f=f, g=g)


def conjugate(inner, to_inner, from_inner, space, name):
    """The basic function on `space` conjugate to `inner` through H = `to_inner` (Definition 9):
    Φ_t(x, y) = H⁻¹(Φ'_t(H x, H y)), so that H(p(t)) = p'(t) (Theorem 10 b).

    If `inner` is dynamical so is the result (Theorem 10 a): its tangent vectors at x are those of
    the inner space at H x, i.e. they are expressed through the differential d_x H.
    """

    def segment(x, y, t):
        return from_inner(inner(to_inner(x), to_inner(y), t))

    f = g = None
    if inner.dynamical:
        def f(x, v):
            return from_inner(inner.f(to_inner(x), v))

        def g(x, y):
            return inner.g(to_inner(x), to_inner(y))

    return BasicFunction(segment, space, name, symmetric=inner.symmetric, f=f, g=g)


def blend(mix, first, second, name=None):
    """Ψ_t(x, y) = Φ̃_t(Φ_t(x, y), Φ'_t(x, y)): `mix` moves from the segment `first` to `second`.

    Theorem 10 c prints Ψ_t(x, y) = Φ̃_t(Φ_t(x, y), Φ_t(x, y)), which is just Φ_t since Φ̃ is
    constant on the diagonal (3); we read it with two basic functions, which is a basic function for
    the same reason: Ψ_0 = Φ̃_0(x, x) = x, Ψ_1 = Φ̃_1(y, y) = y and Ψ_t(x, x) = x.
    """
    if not (mix.space is first.space is second.space):
        raise ValueError("blend: the three basic functions must live on the same space object")
    symmetric = mix.symmetric and first.symmetric and second.symmetric and first is second

    def segment(x, y, t):
        return mix(first(x, y, t), second(x, y, t), t)

    return BasicFunction(segment, mix.space, name or f"blend({mix.name}; {first.name}, {second.name})",
                         symmetric=symmetric)
