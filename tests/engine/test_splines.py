"""Splines: layouts of control points into Bézier segments, C⁰ / C¹ joins, closing, insertion
and removal of control points."""

import numpy as np
import pytest

import manifolds as mf
from helpers import derivative, relative_error
from manifolds import splines


@pytest.fixture
def rng():
    return np.random.default_rng(44)


def test_segment_indices_of_each_layout():
    assert splines.segment_indices(4, "SINGLE").tolist() == [[0, 1, 2, 3]]
    assert splines.segment_indices(3, "SINGLE", cyclic=True).tolist() == [[0, 1, 2, 0]]
    assert splines.segment_indices(7, "C0", 3).tolist() == [[0, 1, 2, 3], [3, 4, 5, 6]]
    assert splines.segment_indices(6, "C1", 3, cyclic=True).tolist() == [[0, 1, 2, 3], [3, 4, 5, 0]]


@pytest.mark.parametrize("count, layout, degree, cyclic, message", [
    (1, "SINGLE", 3, False, "at least two"),
    (6, "C0", 3, False, "one more than a multiple of 3"),
    (7, "C0", 3, True, "a multiple of 3"),
    (5, "C1", 1, False, "degree ≥ 2"),
    (4, "C1", 2, True, "degree ≥ 3"),
    (4, "C2", 3, False, "layout"),
])
def test_bad_layouts_are_errors(count, layout, degree, cyclic, message):
    with pytest.raises(mf.ManifoldError, match=message):
        splines.segment_indices(count, layout, degree, cyclic)


def test_euclidean_chain_is_the_classical_piecewise_bezier(rng):
    r3 = mf.Euclidean(3)
    controls = rng.normal(size=(7, 3))
    segments = splines.spline_segments(r3, controls, "C0", 3)
    points = splines.evaluate(r3.geodesic, segments, "DIRECT", samples=11)
    t = np.linspace(0, 1, 11)
    basis = mf.bernstein_basis(3, t)
    classical = np.concatenate([basis @ controls[:4], (basis @ controls[3:])[1:]])
    assert points.shape == (21, 3)
    assert relative_error(points, classical) < 1e-12


def test_c1_chain_on_the_sphere_has_equal_velocities_at_the_junction(rng):
    s2 = mf.Sphere(2)
    controls = s2.random(rng, (7,))
    controls = s2.exp(controls[:1], 0.4 * s2.log(controls[:1], controls))   # a local patch
    segments = splines.spline_segments(s2, controls, "C1", 3)
    # the stored handle is replaced by the mirrored one; the C⁰ chain keeps it
    assert not np.allclose(segments[1, 1], controls[4])
    ending = derivative(lambda t: mf.bezier(s2.geodesic, segments[0], t), 1.0)
    starting = derivative(lambda t: mf.bezier(s2.geodesic, segments[1], t), 0.0)
    assert relative_error(starting, ending) < 1e-6
    kinked = splines.spline_segments(s2, controls, "C0", 3)
    ending = derivative(lambda t: mf.bezier(s2.geodesic, kinked[0], t), 1.0)
    starting = derivative(lambda t: mf.bezier(s2.geodesic, kinked[1], t), 0.0)
    assert relative_error(starting, ending) > 1e-3


def test_closed_curves_return_to_the_first_point(rng):
    s2 = mf.Sphere(2)
    controls = s2.exp(np.array([0.0, 0.0, 1.0]), 0.5 * np.c_[rng.normal(size=(6, 2)), np.zeros(6)])
    for layout in ("SINGLE", "C0", "C1"):
        segments = splines.spline_segments(s2, controls, layout, 3, cyclic=True)
        points = splines.evaluate(s2.geodesic, segments, "DIRECT", samples=9)
        assert relative_error(points[-1], controls[0]) < 1e-12 and relative_error(points[0], controls[0]) < 1e-12
    closed = splines.spline_segments(s2, controls, "C1", 3, cyclic=True)
    ending = derivative(lambda t: mf.bezier(s2.geodesic, closed[-1], t), 1.0)
    starting = derivative(lambda t: mf.bezier(s2.geodesic, closed[0], t), 0.0)
    assert relative_error(starting, ending) < 1e-6


@pytest.mark.parametrize("evaluation", ["DIRECT", "SUBDIVISION", "INTERPOLATE"])
def test_evaluations_give_one_polyline(rng, evaluation):
    r3 = mf.Euclidean(3)
    controls = rng.normal(size=(7, 3))
    segments = splines.spline_segments(r3, controls, "C0", 3)
    points = splines.evaluate(r3.geodesic, segments, evaluation, samples=13, depth=4)
    assert points.shape == ((2 * 16 + 1) if evaluation == "SUBDIVISION" else (2 * 12 + 1), 3)
    assert relative_error(points[[0, -1]], controls[[0, -1]]) < 1e-12
    if evaluation == "INTERPOLATE":            # Aitken passes through every control point
        assert relative_error(points[::4], controls) < 1e-12


@pytest.mark.parametrize("layout", ["C0"])
def test_splitting_a_euclidean_segment_keeps_the_curve(rng, layout):
    r3 = mf.Euclidean(3)
    controls = rng.normal(size=(7, 3))
    more = splines.split_segment(r3.geodesic, controls, layout, 3, index=4)
    assert len(more) == 10
    # the second segment, split in two: each half at 9 samples is the whole at 17
    before = splines.evaluate(r3.geodesic, splines.spline_segments(r3, controls, layout, 3), "DIRECT", samples=17)
    after = splines.evaluate(r3.geodesic, splines.spline_segments(r3, more, layout, 3), "DIRECT", samples=9)
    assert relative_error(after[8:], before[16:]) < 1e-12
    assert relative_error(after[:9], before[:17:2]) < 1e-12


def test_splitting_a_c1_segment_keeps_its_second_half_and_the_joins_smooth(rng):
    """Each half of a split segment runs at half speed, so the C¹ rule (equal speeds at joins)
    moves the first half's start handle; the second half and the new join stay as they were."""
    r3 = mf.Euclidean(3)
    controls = rng.normal(size=(7, 3))
    more = splines.split_segment(r3.geodesic, controls, "C1", 3, index=4)
    before = splines.evaluate(r3.geodesic, splines.spline_segments(r3, controls, "C1", 3), "DIRECT", samples=17)
    after = splines.evaluate(r3.geodesic, splines.spline_segments(r3, more, "C1", 3), "DIRECT", samples=9)
    assert relative_error(after[16:], before[24:]) < 1e-12
    segments = splines.spline_segments(r3, more, "C1", 3)
    for j in (1, 2):
        assert relative_error(segments[j, 1] - segments[j, 0], segments[j - 1, -1] - segments[j - 1, -2]) < 1e-12


def test_splitting_a_single_curve_inserts_the_midpoint(rng):
    s2 = mf.Sphere(2)
    controls = s2.random(rng, (3,))
    more = splines.split_segment(s2.geodesic, controls, "SINGLE", 3, index=1)
    assert len(more) == 4
    assert relative_error(s2.dist(more[1], more[2]), s2.dist(more[2], more[3])) < 1e-12


def test_removing_keeps_a_valid_chain():
    keep = splines.remove_points(7, "C0", 3, index=1)
    assert np.flatnonzero(keep).tolist() == [0, 4, 5, 6]
    keep = splines.remove_points(7, "C1", 3, index=6)
    assert np.flatnonzero(keep).tolist() == [0, 1, 2, 6]
    assert np.flatnonzero(splines.remove_points(3, "SINGLE", 3, index=1)).tolist() == [0, 2]
    with pytest.raises(mf.ManifoldError, match="at least two"):
        splines.remove_points(2, "SINGLE", 3, index=0)
    with pytest.raises(mf.ManifoldError, match="one segment"):
        splines.remove_points(4, "C0", 3, index=0)
