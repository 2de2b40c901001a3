"""The paper's statements, checked on every basic function of every space (tests/engine/cases.py)."""

import numpy as np
import pytest

import manifolds as mf
from cases import CASES
from helpers import derivative, max_residual, nearest_on_segment, relative_error

T = np.linspace(0.0, 1.0, 33)
ids = [case.name for case in CASES]


@pytest.fixture
def rng():
    return np.random.default_rng(20130618)


@pytest.mark.parametrize("case", CASES, ids=ids)
@pytest.mark.parametrize("degree", [1, 3, 7])
def test_endpoints_are_interpolated(case, degree, rng):
    """Definition 2: p(0) = p_0 and p(1) = p_n."""
    controls = case.controls(rng, degree + 1, batch=(2,))
    curve = mf.bezier(case.phi, controls, T)
    assert relative_error(curve[:, 0], controls[:, 0]) < 1e-12
    assert relative_error(curve[:, -1], controls[:, -1]) < 1e-12


@pytest.mark.parametrize("case", CASES, ids=ids)
def test_results_stay_on_the_manifold(case, rng):
    controls = case.controls(rng, 6, batch=(3,))
    curve = mf.bezier(case.phi, controls, np.linspace(0, 1, 200))
    assert np.all(np.isfinite(curve))
    assert max_residual(case.space, curve) < 1e-10


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.symmetric], ids=lambda c: c.name)
def test_reversal_symmetry(case, rng):
    """B(p_n, …, p_0) = B(p_0, …, p_n), with p_reversed(t) = p(1 − t) when Φ_t(x, y) = Φ_{1−t}(y, x)."""
    controls = case.controls(rng, 5)
    forward = mf.bezier(case.phi, controls, T)
    backward = mf.bezier(case.phi, controls[::-1], 1.0 - T)
    assert relative_error(backward, forward) < 1e-10


def test_non_symmetric_basic_functions_are_flagged(rng):
    """Φ_t(x, y) ≠ Φ_{1−t}(y, x) for the ones not marked symmetric (so the flag is not vacuous)."""
    for case in CASES:
        if case.phi.symmetric:
            continue
        x, y = case.controls(rng, 2)
        gap = relative_error(case.phi(y, x, 0.3), case.phi(x, y, 0.7))
        assert gap > 1e-6, case.name


@pytest.mark.parametrize("case", [c for c in CASES if c.segmenting], ids=lambda c: c.name)
def test_controls_on_a_segment_give_that_segment(case, rng):
    """p_1, …, p_{n−1} ∈ L(p_0, p_n) ⟹ B(p_0, …, p_n) = L(p_0, p_n) (after Definition 7)."""
    x, y = case.controls(rng, 2)
    inner = case.phi(np.broadcast_to(x, (3,) + x.shape), np.broadcast_to(y, (3,) + y.shape),
                     np.array([0.2, 0.45, 0.8]))
    controls = np.concatenate([x[None], inner, y[None]])
    curve = mf.bezier(case.phi, controls, np.linspace(0, 1, 41))
    assert nearest_on_segment(case.phi, x, y, curve).max() < 1e-9


@pytest.mark.parametrize("case", CASES, ids=ids)
@pytest.mark.parametrize("degree", [2, 3, 5])
def test_endpoint_velocity(case, degree, rng):
    """Theorem 8 c: ṗ(0) = n Δp_0 and ṗ(1) = n Δp_{n−1}.

    Differentiating Definition 2 at t = 0 with Φ_0(a, b) = a gives ṗ(0) = n Φ̇_0(p_0, p_1) for any
    smooth Φ, and at t = 1 with Φ_1(a, b) = b, ṗ(1) = n Φ̇_1(p_{n−1}, p_n); local rigidity makes
    Φ̇_0 = g (checked in closed form), and symmetry makes Φ̇_1(p_{n−1}, p_n) = −g(p_n, p_{n−1}).
    """
    controls = case.controls(rng, degree + 1)
    phi = case.phi

    def edge(i):
        return lambda t: phi(np.broadcast_to(controls[i], (len(t),) + controls[i].shape),
                             np.broadcast_to(controls[i + 1], (len(t),) + controls[i].shape), t)

    start = derivative(lambda t: mf.bezier(phi, controls, t), 0.0)
    end = derivative(lambda t: mf.bezier(phi, controls, t), 1.0)
    assert relative_error(start, degree * derivative(edge(0), 0.0)) < 1e-6
    assert relative_error(end, degree * derivative(edge(degree - 1), 1.0)) < 1e-6
    if phi.dynamical and case.ambient_g:
        space = case.space
        assert relative_error(start, degree * space.tangent_to_ambient(controls[0], phi.g(controls[0], controls[1]))) < 1e-6
        if phi.symmetric:
            assert relative_error(end, -degree * space.tangent_to_ambient(controls[-1], phi.g(controls[-1], controls[-2]))) < 1e-6


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.dynamical], ids=lambda c: c.name)
def test_dynamical_pair_identities(case, rng):
    """Definition 6: Φ_t = f(x, t g(x, y)), f(x, 0) = x and f(x, g(x, y)) = y."""
    x, y = case.controls(rng, 2, batch=(4,)).swapaxes(0, 1)
    phi, expand = case.phi, case.space.expand
    v = phi.g(x, y)
    assert relative_error(phi.f(x, 0.0 * v), x) < 1e-12
    assert relative_error(phi.f(x, v), y) < 1e-10
    assert relative_error(phi(x, y, 0.3), phi.f(x, expand(0.3) * v)) < 1e-12


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.dynamical and c.segmenting], ids=lambda c: c.name)
def test_dynamical_functions_are_segmenting(case, rng):
    """Definition 13: y ∈ L(x, z) ⟹ L(x, y) ∪ L(y, z) = L(x, z); here, L(y, z) ⊂ L(x, z)."""
    x, z = case.controls(rng, 2)
    y = case.phi(x, z, 0.35)
    u = np.linspace(0, 1, 15)
    rest = case.phi(np.broadcast_to(y, (15,) + y.shape), np.broadcast_to(z, (15,) + z.shape), u)
    assert nearest_on_segment(case.phi, x, z, rest).max() < 1e-9


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.dynamical and not c.segmenting], ids=lambda c: c.name)
def test_dynamical_but_not_segmenting(case, rng):
    """The paper's "every dynamical function is segmenting" needs more than Definition 6: L(x, y)
    ⊂ L(x, z) follows from g(x, f(x, s g)) = s g, but L(y, z) ⊂ L(x, z) does not (here Cayley's
    rotation and a linear translation disagree about where y lies). So the flag is not vacuous."""
    x, z = case.controls(rng, 2)
    y = case.phi(x, z, 0.35)
    u = np.linspace(0, 1, 15)
    head = case.phi(np.broadcast_to(x, (15,) + x.shape), np.broadcast_to(y, (15,) + y.shape), u)
    assert nearest_on_segment(case.phi, x, z, head).max() < 1e-9
    rest = case.phi(np.broadcast_to(y, (15,) + y.shape), np.broadcast_to(z, (15,) + z.shape), u)
    assert nearest_on_segment(case.phi, x, z, rest).max() > 1e-5


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.f == c.space.exp], ids=lambda c: c.name)
def test_geodesics_have_the_flow_property(case, rng):
    """f(x, (s + t) g) = f(f(x, t g), s g) in segment form: Φ_s(Φ_t(x, y), y) = Φ_{s+t−st}(x, y)."""
    x, y = case.controls(rng, 2, batch=(4,)).swapaxes(0, 1)
    s, t = 0.4, 0.25
    assert relative_error(case.phi(case.phi(x, y, t), y, s), case.phi(x, y, s + t - s * t)) < 1e-9


@pytest.mark.parametrize("case", [c for c in CASES if c.act is not None], ids=lambda c: c.name)
def test_equivariance(case, rng):
    """Theorem 8 a: h B(p_0, …, p_n) = B(h p_0, …, h p_n) for a segment-equivariant action."""
    controls = case.controls(rng, 5)
    act = case.act(rng)
    moved = mf.bezier(case.phi, act(controls), T)
    assert relative_error(moved, act(mf.bezier(case.phi, controls, T))) < 1e-9


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.f == c.space.exp], ids=lambda c: c.name)
def test_exp_after_log_is_identity(case, rng):
    space = case.space
    x, y = case.controls(rng, 2, batch=(50,)).swapaxes(0, 1)
    assert relative_error(space.exp(x, space.log(x, y)), y) < 1e-10
    v = space.random_tangent(rng, x, 0.3)
    assert relative_error(space.log(x, space.exp(x, v)), v) < 1e-9


@pytest.mark.parametrize("case", [c for c in CASES if c.phi.f == c.space.exp], ids=lambda c: c.name)
def test_distance_is_the_length_of_log_and_scales_along_the_geodesic(case, rng):
    space = case.space
    x, y = case.controls(rng, 2, batch=(20,)).swapaxes(0, 1)
    d = space.dist(x, y)
    assert np.all(d >= 0)
    assert relative_error(space.dist(x, case.phi(x, y, 0.3)), 0.3 * d) < 1e-9
    assert relative_error(space.dist(y, x), d) < 1e-9


@pytest.mark.parametrize("case", CASES, ids=ids)
def test_batches_equal_single_curves(case, rng):
    """The batch axis is only a batch: each curve of a batch equals the curve evaluated alone,
    also across evaluation chunks."""
    controls = case.controls(rng, 4, batch=(3,))
    t = np.linspace(0, 1, 5000)
    together = mf.bezier(case.phi, controls, t)
    for i in range(3):
        assert relative_error(together[i], mf.bezier(case.phi, controls[i], t)) < 1e-13
