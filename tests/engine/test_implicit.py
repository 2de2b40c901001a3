"""Implicit surfaces h⁻¹(0) (Example 11, Example 15 on M, the analytic torus of Fig. 1): the
space runs the de Casteljau engine unchanged, its curves lie on M, its intrinsic geodesics are
the closed forms where there are some, and bad input fails clearly.

Tolerances: points on M to 1e-10 of the surface's size (Newton stops at 1e-12, the geodesic
integrator's extrapolated end is projected there); geodesics against closed forms to 1e-8 (the
integrator's error is about 1e-10 per feature size of length, tolerances.GEODESIC_STEP)."""

import numpy as np
import pytest

import manifolds as mf
from manifolds import implicit, splines

ON_SURFACE = 1e-10
GEODESIC = 1e-8


@pytest.fixture
def rng():
    return np.random.default_rng(19)


def torus_point(major, minor, u, v):
    """The torus point at angle u round the z axis and v round the tube (radians)."""
    ring = major + minor * np.cos(v)
    return np.stack([ring * np.cos(u), ring * np.sin(u), minor * np.sin(v)], axis=-1)


TORUS = implicit.surface(implicit.torus(1.0, 0.42))
FIG1_CONTROLS = torus_point(1.0, 0.42, np.radians([-160.0, -95.0, -40.0, 25.0]), np.radians([60.0, 165.0, 0.0, 120.0]))


def offsets(space, points):
    """|h| / |∇h| (the distance to M to first order) relative to the surface's size."""
    return list(space.conditions(points))[1][1]


def surfaces():
    """One of each kind of h, with four control points on it."""
    metaball = implicit.metaball(0.6, [
        {"co": (0.0, 0.0, 0.0), "radius": 1.2, "stiffness": 2.0},
        {"co": (0.9, 0.3, 0.0), "radius": 1.0, "stiffness": 2.0},
        {"co": (-0.2, 0.8, 0.4), "radius": 0.9, "stiffness": 2.0, "type": "ELLIPSOID", "size": (1.3, 0.8, 1.0)}])
    kinds = {
        "sphere": implicit.sphere(1.5, (0.2, -0.1, 0.3)),
        "ellipsoid": implicit.ellipsoid((1.2, 0.8, 0.6)),
        "torus": implicit.torus(1.0, 0.42),
        "expression": implicit.expression("x**2 + y**2 / 2 + z**4 - 1", bounds=[[-1, -1.5, -1], [1, 1.5, 1]],
                                          feature_size=0.4),
        "metaball": metaball,
        "moved torus": implicit.transformed(implicit.torus(1.0, 0.42), [[0, -1.5, 0, 0.3], [1.5, 0, 0, -0.2],
                                                                        [0, 0, 1.2, 1.0], [0, 0, 0, 1]]),
    }
    return kinds


@pytest.mark.parametrize("kind", list(surfaces()))
@pytest.mark.parametrize("basic", ["geodesic", "projection", "tangent_projection"])
def test_every_curve_point_lies_on_the_surface(kind, basic):
    function = surfaces()[kind]
    space = implicit.surface(function)
    # Four control points a short walk apart: within the reach, where every Φ is defined.
    start = space.random(np.random.default_rng(3), 1)
    walk = [start[0]]
    rng = np.random.default_rng(4)
    for _ in range(3):
        walk.append(space.exp(walk[-1], space.random_tangent(rng, walk[-1], 0.6 * function.feature_size)))
    controls = np.array(walk)
    phi = getattr(space, basic)
    t = np.linspace(0.0, 1.0, 33)
    curve = mf.bezier(phi, controls, t)
    assert offsets(space, curve).max() <= ON_SURFACE
    assert np.allclose(curve[[0, -1]], controls[[0, -1]], atol=1e-9 * function.scale)
    traced = mf.trace_by_subdivision(phi, controls, 3)
    assert offsets(space, traced).max() <= ON_SURFACE


def test_the_intrinsic_geodesic_on_a_sphere_is_the_great_circle(rng):
    radius, centre = 2.0, np.array([0.3, -0.4, 0.5])
    space = implicit.surface(implicit.sphere(radius, centre))
    s2 = mf.Sphere(2)
    x = s2.random(rng, 40)
    v = s2.random_tangent(rng, x) * rng.uniform(0.05, 2.5, (40, 1))
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    slerp = np.cos(length) * x + np.sin(length) * v / length            # exp on the unit sphere
    got = space.exp(centre + radius * x, radius * v)
    assert np.abs(got - (centre + radius * slerp)).max() <= GEODESIC * radius
    # log inverts it (shooting) and is S²'s log scaled.
    y = s2.random(rng, 40)
    y = y[s2.angle(x, y) < 2.8]
    xs = x[:len(y)]
    logged = space.log(centre + radius * xs, centre + radius * y)
    assert np.abs(logged - radius * s2.log(xs, y)).max() <= GEODESIC * radius
    assert np.abs(space.dist(centre + radius * xs, centre + radius * y) - radius * s2.angle(xs, y)).max() <= GEODESIC


def test_de_casteljau_on_the_implicit_sphere_is_the_S2_curve():
    space = implicit.surface(implicit.sphere())
    s2 = mf.Sphere(2)
    controls = s2.from_directions([[1, 0, 0.2], [0.6, 0.7, 0.4], [0, 1, 0.3], [-0.4, 0.7, 0.6]])
    t = np.linspace(0.0, 1.0, 40)
    assert np.abs(mf.bezier(space.geodesic, controls, t) - mf.bezier(s2.geodesic, controls, t)).max() <= GEODESIC
    assert np.abs(mf.aitken(space.geodesic, controls, t) - mf.aitken(s2.geodesic, controls, t)).max() <= GEODESIC
    left, right = mf.subdivide(space.geodesic, controls, 0.3)
    expected = mf.subdivide(s2.geodesic, controls, 0.3)
    assert np.abs(left - expected[0]).max() <= GEODESIC and np.abs(right - expected[1]).max() <= GEODESIC
    # Example 15's tangent-plane pair is S²'s too (n = ∇h / |∇h| = x).
    assert np.abs(mf.bezier(space.tangent_projection, controls, t)
                  - mf.bezier(s2.tangent_projection, controls, t)).max() <= 1e-10


def test_splines_run_on_the_implicit_space():
    controls = torus_point(1.0, 0.42, np.radians([0, 30, 60, 90, 120, 150, 180]), np.radians([0, 40, 90, 130, 90, 40, 0]))
    segments = splines.spline_segments(TORUS, controls, "C1", 3)
    points = splines.evaluate(TORUS.geodesic, segments, "DIRECT", samples=9)
    assert offsets(TORUS, points).max() <= ON_SURFACE
    # The C¹ join: the mirrored handle is exp(junction, −log(junction, handle)), on M.
    assert np.allclose(TORUS.log(segments[1][0], segments[1][1]), -TORUS.log(segments[0][-1], segments[0][-2]),
                       atol=GEODESIC)


def test_torus_geodesics_keep_clairauts_quantity(rng):
    """On a surface of revolution round z, r² dφ/ds = (x y′ − y x′) / |v| is constant along a
    geodesic (Clairaut): along the integrated geodesic, at its end and at points between."""
    x = TORUS.random(rng, 30)
    v = TORUS.random_tangent(rng, x)
    v *= rng.uniform(0.2, 3.0, (30, 1)) / np.linalg.norm(v, axis=-1, keepdims=True)
    speed = np.linalg.norm(v, axis=-1)

    def clairaut(p, w):
        return (p[..., 0] * w[..., 1] - p[..., 1] * w[..., 0]) / speed

    for fraction in (0.25, 0.5, 1.0):
        end, velocity = TORUS.geodesic_flow(x, fraction * v)
        assert np.abs(clairaut(end, velocity / fraction) - clairaut(x, v)).max() <= GEODESIC
        assert np.abs(np.linalg.norm(velocity, axis=-1) / (fraction * speed) - 1).max() <= GEODESIC
        assert offsets(TORUS, end).max() <= ON_SURFACE


def test_exp_and_log_are_inverse_on_an_ellipsoid(rng):
    space = implicit.surface(implicit.ellipsoid((1.2, 0.9, 0.7)))
    x = space.random(rng, 20)
    v = space.random_tangent(rng, x)
    v *= 0.8 / np.linalg.norm(v, axis=-1, keepdims=True)
    y = space.exp(x, v)
    assert np.abs(space.log(x, y) - v).max() <= GEODESIC
    assert np.abs(space.exp(x, space.log(x, y)) - y).max() <= GEODESIC
    assert np.all(space.log(x, x) == 0)


def test_projection_and_intrinsic_variants_agree_as_control_points_come_together():
    """Both Φ agree with the chord to first order, so the two cubics differ by o(ε) for control
    points ε apart: halving ε more than halves their distance (here it quarters it)."""
    centre = torus_point(1.0, 0.42, 0.3, 2.0)
    directions = TORUS.to_tangent(np.broadcast_to(centre, (4, 3)), [[0, 0, 0], [1, 0.2, 0.1], [0.4, 1, 0.5], [-0.3, 0.8, 1]])
    t = np.linspace(0.0, 1.0, 17)
    gaps = []
    for size in (0.4, 0.2, 0.1, 0.05):
        controls = TORUS.exp(np.broadcast_to(centre, (4, 3)), size * directions)
        gap = np.abs(mf.bezier(TORUS.geodesic, controls, t) - mf.bezier(TORUS.projection, controls, t)).max()
        gaps.append(gap / size)
    ratios = np.array(gaps[1:]) / np.array(gaps[:-1])
    assert np.all(ratios < 0.6), (gaps, ratios)
    assert gaps[-1] < 0.01


def test_the_expression_torus_is_the_analytic_torus():
    """A user's expression with the gradient by central differences gives the analytic torus's
    curves: to the differences' accuracy (about 1e-9 here)."""
    expression = implicit.expression("(sqrt(x**2 + y**2) - 1)**2 + z**2 - 0.42**2",
                                     bounds=[[-1.42, -1.42, -0.42], [1.42, 1.42, 0.42]], feature_size=0.42)
    space = implicit.surface(expression)
    t = np.linspace(0.0, 1.0, 17)
    for name in ("projection", "geodesic"):
        ours = mf.bezier(getattr(space, name), FIG1_CONTROLS, t)
        analytic = mf.bezier(getattr(TORUS, name), FIG1_CONTROLS, t)
        assert np.abs(ours - analytic).max() <= 1e-7


def test_expression_gradients_given_as_expressions():
    expression = implicit.expression("x**2 + y**2 + z**2 - 4", bounds=[[-2] * 3, [2] * 3], feature_size=2.0,
                                     gradient=["2*x", "2*y", "2*z"])
    point = np.array([[1.0, 1.0, np.sqrt(2.0)]])
    assert np.allclose(expression.gradient(point), 2 * point)
    assert np.allclose(implicit.surface(expression).closest_points([[3.0, 0.0, 0.0]]), [[2.0, 0.0, 0.0]])


def test_a_lone_metaball_is_the_sphere_blender_draws():
    """One ball of radius R and stiffness s at threshold τ: s (1 − r²/R²)³ = τ at
    r = R √(1 − (τ/s)^⅓); its gradient matches central differences of its field."""
    ball = implicit.metaball(0.6, [{"co": (0.5, -0.2, 0.1), "radius": 2.0, "stiffness": 2.0}])
    radius = 2.0 * np.sqrt(1.0 - np.cbrt(0.6 / 2.0))
    space = implicit.surface(ball)
    points = space.closest_points(np.random.default_rng(1).uniform(-1, 1, (20, 3)) + [0.5, -0.2, 0.1])
    assert np.abs(np.linalg.norm(points - [0.5, -0.2, 0.1], axis=-1) - radius).max() <= 1e-10
    field = surfaces()["metaball"]
    sample = np.random.default_rng(2).uniform(-1, 1, (3, 50))
    _, analytic = field.evaluate_with_gradient(sample)
    _, differences = implicit.ImplicitFunction.evaluate_with_gradient(field, sample)
    assert np.abs(analytic - differences).max() <= 1e-7 * np.abs(analytic).max()   # the differences' error
    hessian = field.hessian(sample)
    differenced = implicit.ImplicitFunction.hessian(field, sample)
    assert np.abs(hessian - differenced).max() <= 1e-5 * np.abs(hessian).max()


def test_transformed_surfaces_follow_their_matrix(rng):
    matrix = np.array([[0, -2.0, 0, 1.0], [2.0, 0, 0, 0.5], [0, 0, 2.0, -1.0], [0, 0, 0, 1]])
    moved = implicit.surface(implicit.transformed(implicit.torus(1.0, 0.42), matrix))
    t = np.linspace(0.0, 1.0, 9)
    placed = FIG1_CONTROLS @ matrix[:3, :3].T + matrix[:3, 3]
    curve = mf.bezier(moved.geodesic, placed, t)
    expected = mf.bezier(TORUS.geodesic, FIG1_CONTROLS, t) @ matrix[:3, :3].T + matrix[:3, 3]
    assert np.abs(curve - expected).max() <= 2 * GEODESIC * 2.0


def test_work_under_way_stops_on_request():
    """A target's should_stop (set by the tools' worker thread) interrupts the integration."""
    target = implicit.ImplicitTarget(implicit.torus(1.0, 0.42))
    target.should_stop = lambda: True
    with pytest.raises(mf.Interrupted, match="stopped on request"):
        mf.bezier(target.geodesic, FIG1_CONTROLS, np.linspace(0, 1, 5))
    target.should_stop = None
    assert offsets(target, mf.bezier(target.geodesic, FIG1_CONTROLS, np.linspace(0, 1, 5))).max() <= ON_SURFACE


# -- errors ----------------------------------------------------------------------------------------

def test_a_projection_that_does_not_converge_says_so():
    nowhere = implicit.surface(implicit.expression("x**2 + y**2 + z**2 + 1", bounds=[[-1] * 3, [1] * 3],
                                                   feature_size=1.0))
    with pytest.raises(mf.ManifoldError, match=r"points\[0\]: the closest-point projection .* did not converge"):
        nowhere.closest_points([[0.5, 0.2, 0.1]])


def test_a_singular_point_is_refused():
    cone = implicit.surface(implicit.expression("x**2 + y**2 - z**2", bounds=[[-1] * 3, [1] * 3], feature_size=0.5,
                                                gradient=["2*x", "2*y", "-2*z"]))
    with pytest.raises(mf.ManifoldError, match=r"control points\[1\]: must satisfy ∇h\(x\) ≠ 0 \(a singular point"):
        mf.bezier(cone.projection, [[0.6, 0.0, 0.6], [0.0, 0.0, 0.0]], [0.5])
    with pytest.raises(mf.ManifoldError, match="∇h = 0"):
        cone.closest_points([[0.0, 0.0, 0.0]])


def test_points_without_a_unique_nearest_point_are_refused():
    """On the long axis of an ellipsoid, inside its medial axis, Newton's method along ∇h reaches
    the axis's end, which is not the nearest point (a saddle of the distance): refused."""
    long = implicit.surface(implicit.ellipsoid((2.0, 1.0, 1.0)))
    with pytest.raises(mf.ManifoldError, match=r"points\[1\]: has no unique nearest point .* medial axis"):
        long.closest_points([[2.1, 0.0, 0.1], [1.0, 0.0, 0.0]])
    with pytest.raises(mf.ManifoldError, match="∇h = 0"):
        TORUS.closest_points([[0.0, 1.0, 0.0]])                # the core circle
    with pytest.raises(mf.ManifoldError, match="not smooth"):
        TORUS.closest_points([[0.0, 0.0, 0.3]])                # the axis, where h has no gradient


def test_points_off_the_surface_are_refused():
    with pytest.raises(mf.ManifoldError, match=r"control points\[2\]: must satisfy h\(x\) = 0"):
        mf.bezier(TORUS.geodesic, np.vstack([FIG1_CONTROLS[:2], FIG1_CONTROLS[2] * 1.05]), [0.5])


def test_shooting_that_cannot_reach_says_so():
    """Two spheres apart: no geodesic joins a point of one to a point of the other."""
    pair = implicit.surface(implicit.expression(
        "minimum((x - 2)**2 + y**2 + z**2 - 1, (x + 2)**2 + y**2 + z**2 - 1)",
        bounds=[[-3, -1, -1], [3, 1, 1]], feature_size=1.0))
    with pytest.raises(mf.ManifoldError, match=r"log\(x, y\)\[0\]: shooting for the geodesic did not converge"):
        pair.log([[1.0, 0.0, 0.0]], [[-1.0, 0.0, 0.0]])


@pytest.mark.parametrize("text, message", [
    ("__import__('os').system('true')", "only the functions .* may be called"),
    ("__builtins__", "unknown name '__builtins__'"),
    ("x.__class__", "attribute is not allowed"),
    ("open('/etc/passwd')", "only the functions .* may be called"),
    ("[x for x in y]", "listcomp is not allowed"),
    ("sin(x, out=y)", "positional arguments only"),
    ("x +", "not a valid expression"),
    ("'text'", "only numbers"),
    ("x if y else z", "use where"),
    ("", "expected an expression"),
])
def test_expressions_run_only_numpy_arithmetic(text, message):
    with pytest.raises(mf.ManifoldError, match=message):
        implicit.expression(text, bounds=[[-1] * 3, [1] * 3], feature_size=1.0)


@pytest.mark.parametrize("build, message", [
    (lambda: implicit.torus(0.3, 0.5), "ring torus"),
    (lambda: implicit.sphere(-1.0), "positive"),
    (lambda: implicit.metaball(0.6, []), "no elements"),
    (lambda: implicit.metaball(3.0, [{"co": (0, 0, 0), "radius": 1.0, "stiffness": 2.0}]), "stiffer than the threshold"),
    (lambda: implicit.transformed(implicit.sphere(), np.diag([1.0, 0.0, 1.0, 1.0])), "singular"),
])
def test_bad_surfaces_are_refused(build, message):
    with pytest.raises(mf.ManifoldError, match=message):
        build()
