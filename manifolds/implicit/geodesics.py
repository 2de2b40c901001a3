"""Geodesics on M = h⁻¹(0) (Example 15 on an implicit surface): exp by integrating the geodesic
equation with RATTLE, log by shooting.

A geodesic is the motion of a free particle held on M by a normal force, x″ = −λ ∇h(x). RATTLE
(Andersen 1983) integrates it with a constraint solve per step:

    x_{k+1} = x_k + Δt v_k + λ ∇h(x_k),   λ such that h(x_{k+1}) = 0 (Newton's method in λ),
    v_{k+1} = the part of (x_{k+1} − x_k) / Δt tangent to M at x_{k+1},

so every step lands on M (to tolerances.PROJECTION), and the method is symplectic and symmetric:
its error after a fixed time is an even series in Δt. exp therefore runs it five times, with
n, 2n, …, 5n steps (n from tolerances.GEODESIC_STEP), in one vectorised loop, and extrapolates the
five end states to Δt → 0 (Richardson, by Neville's scheme in Δt²): order 10, with steps a fifth
the length of the shortest of them. The extrapolated point is then projected onto M and its
velocity onto the tangent plane. On rotation-symmetric surfaces each RATTLE run keeps the angular
momentum about the axis exactly (Clairaut's relation), the extrapolation to its error.

A run may also stop over at a time τ ∈ [0, 1] of its geodesic (its steps before and after τ
both scale with the run, so the extrapolation holds there too): shooting for log(x, y) then
gives exp(x, τ log(x, y)) from the same integration, which is the geodesic basic function
Φ_τ(x, y) without a second pass.

Arrays are coordinate-first, (3, B). Every trajectory has its own step count; the runs are sorted
by it, so that the ones still running are a leading slice of the arrays at every step.
"""

import numpy as np

from .. import tolerances
from ..errors import Interrupted, ManifoldError
from .projection import check_regular, closest_points, dot, fail_at, tangent_frames

TINY = np.finfo(float).tiny

#: Step-count multiples of the extrapolated runs.
RUNS = np.array([1, 2, 3, 4, 5])

#: The runs whose differences give shooting's Jacobian once it is close (Newton needs it to a
#: few digits only; the miss is always the accurate flow's).
JACOBIAN_RUNS = RUNS[:3]

#: While its miss is above ROUGH_UNTIL feature sizes, shooting aims with the first two RATTLE
#: runs only (miss and Jacobian both): their error, about 10⁻⁴ of the feature size, does not
#: matter far from the target, and they cost a fifth of the accurate flow.
ROUGH_RUNS = RUNS[:2]
ROUGH_UNTIL = 1e-2

#: A miss below this times √(tolerance × feature size) is finished by one Newton step with no
#: integration after it (the step's own error is about |miss|² / feature size).
LINEAR_FINISH = 0.1

#: RATTLE steps between looks at a `should_stop` set on the field (by another thread).
STOP_CHECK = 8

#: Newton iterations of one RATTLE constraint solve (two or three are usual).
SOLVE_ITERATIONS = 12

#: Shooting iterations aimed with the rough integration at most (then the accurate one goes on).
MOST_ROUGH_SHOTS = 12

#: Shooting iterations of log before it gives up.
MOST_SHOTS = 30

#: The difference step of the shooting Jacobian, as a fraction of the feature size.
JACOBIAN_STEP = 1e-7

#: Samples of the projected chord whose length starts the shooting.
GUESS_SAMPLES = 8


def base_steps(field, velocity):
    """Steps n of the shortest run for tangent vectors (3, B): one per GEODESIC_STEP feature sizes."""
    length = np.sqrt(dot(velocity, velocity))
    return np.maximum(1, np.ceil(length / (tolerances.GEODESIC_STEP * field.feature_size))).astype(int)


def _rattle(field, position, velocity, before, after, fraction, name, shape, columns):
    """Run RATTLE over unit time for trajectories (3, K): `before` (K,) steps up to the time
    `fraction` (K,), then `after` (K,) steps to 1. Returns the end positions and velocities and
    those at `fraction`, each (3, K)."""
    total = before + after
    order = np.argsort(-total, kind="stable")
    x, v = position[:, order].copy(), velocity[:, order].copy()
    before, after, fraction, total = before[order], after[order], fraction[order], total[order]
    first_step = fraction / np.maximum(before, 1)
    second_step = (1.0 - fraction) / np.maximum(after, 1)
    stopping = bool(np.any(after > 0))
    stop_x, stop_v = x.copy(), v.copy()              # stays the start where before = 0
    _, g = field.evaluate_with_gradient(x)
    check_regular(field, g, name, columns[order], shape, " on the geodesic")
    g2 = dot(g, g)
    history = np.zeros((3, x.shape[1]))              # λ / Δt² of the last three steps: the predictor
    tol = tolerances.PROJECTION * field.scale
    running = np.searchsorted(-total, -np.arange(int(total[0])), side="left")   # trajectories with total > k
    should_stop = getattr(field, "should_stop", None)
    for k, a in enumerate(running):
        if should_stop is not None and k % STOP_CHECK == 0 and should_stop():
            raise Interrupted(f"{field.name}: geodesic integration stopped on request")
        xa, va, ga = x[:, :a], v[:, :a], g[:, :a]
        dta = np.where(k < before[:a], first_step[:a], second_step[:a]) if stopping else first_step[:a]
        h = history[:, :a]
        guess = h[0] if k < 2 else (2.0 * h[0] - h[1] if k < 3 else 3.0 * (h[0] - h[1]) + h[2])
        lam = guess * (dta * dta)
        point = xa + dta * va + lam * ga
        slack = tol / np.sqrt(g2[:a].max())
        for _ in range(SOLVE_ITERATIONS):
            value, gradient = field.evaluate_with_gradient(point)
            correction = value / dot(gradient, ga)
            lam -= correction
            point -= correction * ga
            if np.abs(correction).max() <= slack:
                break
        else:
            check_regular(field, gradient, name, columns[order[:a]], shape, " on the geodesic")
            fail_at(~(np.abs(correction) <= slack), columns[order[:a]], shape, name,
                    "a RATTLE step of the geodesic found no point of M: the geodesic runs where h is not "
                    "smooth, or its step is too long for the surface's feature size")
        chord = (point - xa) / dta
        length2 = dot(gradient, gradient)
        v[:, :a] = chord - (dot(chord, gradient) / length2) * gradient
        x[:, :a], g[:, :a], g2[:a] = point, gradient, length2
        history[2, :a], history[1, :a], history[0, :a] = h[1], h[0], lam / (dta * dta)
        if stopping:
            stops = np.flatnonzero(before[:a] == k + 1)
            if stops.size:
                stop_x[:, stops], stop_v[:, stops] = x[:, stops], v[:, stops]
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    if not stopping:
        stop_x, stop_v = x, v
    return x[:, inverse], v[:, inverse], stop_x[:, inverse], stop_v[:, inverse]


def _extrapolate(states, runs=RUNS):
    """Neville's scheme to Δt → 0 for states (S, 3, B) of the `runs` (Δt ∝ 1 / runs): the
    extrapolated state and the size of its last correction (an error estimate)."""
    table = list(states)
    if len(runs) == 1:
        return table[0], np.full(table[0].shape[1], np.inf)
    for j in range(1, len(runs)):
        for i in range(len(runs) - 1, j - 1, -1):
            ratio = (runs[i] / runs[i - j]) ** 2
            table[i] = table[i] + (table[i] - table[i - 1]) / (ratio - 1.0)
    change = table[-1] - table[-2]
    return table[-1], np.sqrt(dot(change, change))


def _settle(field, point, speed, name, shape):
    """An extrapolated state put back on M: the point projected, the velocity made tangent."""
    point = closest_points(field, point, name, shape)
    _, gradient = field.evaluate_with_gradient(point)
    return point, speed - (dot(speed, gradient) / dot(gradient, gradient)) * gradient


def flow(field, position, velocity, name="exp", shape=None, steps=None, runs=RUNS):
    """exp(x, v) and the geodesic's velocity there, for columns (3, B) of points on M and tangent
    vectors; `steps` (B,) overrides the base step counts (shooting keeps them fixed while it
    differentiates); `runs` (a leading part of RUNS) trades accuracy for time. Returns end points
    on M, their velocities and an error estimate (B,)."""
    point, speed, estimate, _ = flows(field, [(position, velocity, steps, runs, None)], name, shape)[0]
    return point, speed, estimate


def flows(field, requests, name="exp", shape=None):
    """Several flows integrated in one vectorised RATTLE loop (a step costs nearly the same for
    any number of columns). Each request is (position, velocity, steps or None, runs, stop or
    None), stop (B,) in [0, 1] a time at which to report the geodesic's point as well. Returns per
    request (end point, end velocity, error estimate, point at stop or None)."""
    positions, velocities, befores, afters, fractions, columns, layout = [], [], [], [], [], [], []
    for position, velocity, steps, runs, stop in requests:
        count = position.shape[1]
        steps = base_steps(field, velocity) if steps is None else steps
        runs = np.asarray(runs)
        if stop is None:
            before, after, fraction = steps, np.zeros_like(steps), np.ones(count)
        else:
            fraction = np.asarray(stop, dtype=np.float64)
            before = np.where(fraction > 0, np.maximum(1, np.ceil(fraction * steps - 1e-9)), 0).astype(int)
            after = np.where(fraction < 1, np.maximum(1, np.ceil((1.0 - fraction) * steps - 1e-9)), 0).astype(int)
        positions.append(np.tile(position, len(runs)))
        velocities.append(np.tile(velocity, len(runs)))
        befores.append(np.repeat(runs, count) * np.tile(before, len(runs)))
        afters.append(np.repeat(runs, count) * np.tile(after, len(runs)))
        fractions.append(np.tile(fraction, len(runs)))
        columns.append(np.tile(np.arange(count), len(runs)))
        layout.append((count, runs, stop is not None))
    shape = shape or (requests[0][0].shape[1],)
    with np.errstate(all="ignore"):
        states = _rattle(field, np.concatenate(positions, axis=1), np.concatenate(velocities, axis=1),
                         np.concatenate(befores), np.concatenate(afters), np.concatenate(fractions),
                         name, shape, np.concatenate(columns))
    results, start = [], 0
    for count, runs, stopping in layout:
        part = slice(start, start + count * len(runs))
        start = part.stop

        def extrapolated(state):
            return _extrapolate(state[:, part].reshape(3, len(runs), count).transpose(1, 0, 2), runs)

        with np.errstate(all="ignore"):
            (point, estimate), (speed, _) = extrapolated(states[0]), extrapolated(states[1])
            stop_point = extrapolated(states[2])[0] if stopping else None
            stop_speed = extrapolated(states[3])[0] if stopping else None
        point, speed = _settle(field, point, speed, name, shape)
        if stopping:
            stop_point, _ = _settle(field, stop_point, stop_speed, name, shape)
        results.append((point, speed, estimate, stop_point))
    return results


def initial_guess(field, x, y, normal, name="log"):
    """The tangent part of y − x, as long as the projected chord proj((1 − s) x + s y): that curve
    joins x to y on M, leaves x along the tangent part of y − x (the projection's differential at
    x is the tangent projection) and is about as long as the geodesic. Where the chord's
    projection is not defined, the tangent part lengthened by the chord's normal part instead
    (for a circular arc of length s and curvature κ, |tangent part| (1 + κ²s²/6) = s + O(s⁵))."""
    chord = y - x
    rise = dot(chord, normal)
    tangent = chord - rise * normal
    length = np.sqrt(dot(tangent, tangent))
    s = np.linspace(0.0, 1.0, GUESS_SAMPLES + 1)[1:-1, None, None]
    try:
        samples = closest_points(field, np.concatenate(list((1.0 - s) * x + s * y), axis=1), name)
    except ManifoldError:
        with np.errstate(all="ignore"):
            bend2 = np.nan_to_num(4.0 * rise * rise / np.maximum(length * length, TINY), posinf=1.0)
        return tangent * (1.0 + np.minimum(bend2, 1.0) / 6.0)
    inner = samples.reshape(3, GUESS_SAMPLES - 1, -1).transpose(1, 0, 2)
    legs = np.diff(np.concatenate([x[None], inner, y[None]]), axis=0)
    arc = np.sum(np.sqrt(np.einsum("kib,kib->kb", legs, legs)), axis=0)
    return tangent * (arc / np.maximum(length, TINY))


def shoot(field, x, y, normal, name="log", shape=None, stop=None):
    """log(x, y): the tangent vector v at x with exp(x, v) = y, by Newton's method on v in a
    tangent frame of x, its Jacobian by differences of exp; from `initial_guess`, aiming with
    the rough integration first (ROUGH_UNTIL). Columns (3, B) of distinct points x ≠ y. With
    `stop` (B,) in [0, 1], also returns exp(x, stop v) from the final integration (else None).
    Raises a ManifoldError naming the first pair that does not converge to tolerances.SHOOTING of
    the surface's size in MOST_SHOTS iterations."""
    count = x.shape[1]
    shape = shape or (count,)
    tol = tolerances.SHOOTING * field.scale
    first, second = tangent_frames(normal)
    v = initial_guess(field, x, y, normal, name)
    step = JACOBIAN_STEP * field.feature_size
    # Newton's method converges quadratically, the miss after a step about |miss|² / feature size:
    # a miss below `linear` is finished by one more step without integrating again.
    linear = LINEAR_FINISH * np.sqrt(tol * field.feature_size)
    aiming = True                                    # the rough stage, until every miss is small
    stopped = None if stop is None else x.copy()
    active = np.arange(count)
    residual = np.full(count, np.inf)
    shots = 0
    for _ in range(MOST_SHOTS):
        xa, va, a = x[:, active], v[:, active], active.size
        steps = base_steps(field, va)
        runs, jacobian_runs = (ROUGH_RUNS, ROUGH_RUNS) if aiming else (RUNS, JACOBIAN_RUNS)
        stops = None if stop is None or aiming else stop[active]
        trial = np.concatenate([va + step * first[:, active], va + step * second[:, active]], axis=1)
        requests = [(xa, va, steps, runs, stops),
                    (np.tile(xa, 2), trial, np.tile(steps, 2), jacobian_runs, None if stops is None else np.tile(stops, 2))]
        if jacobian_runs is not runs:
            requests.append((xa, va, steps, jacobian_runs, stops))
        results = flows(field, requests, name, shape)
        ends, at_stop = results[0][0], results[0][3]
        _, _, _, base_stop = base_result = results[2] if len(results) == 3 else results[0]
        base = base_result[0]
        jacobian = [(results[1][0][:, a * i:a * (i + 1)] - base) / step for i in range(2)]
        miss = ends - y[:, active]
        residual[active] = np.sqrt(dot(miss, miss))
        change, coefficients = _gauss_newton(jacobian, miss, first[:, active], second[:, active],
                                             np.sqrt(dot(va, va)) + field.feature_size)
        if aiming:
            shots += 1
            aiming = shots < MOST_ROUGH_SHOTS and not np.all(residual[active] <= ROUGH_UNTIL * field.feature_size)
            v[:, active] += change
            continue
        hit, close = residual[active] <= tol, (residual[active] > tol) & (residual[active] <= linear)
        v[:, active[close]] += change[:, close]
        if stop is not None:
            stopped[:, active[hit]] = at_stop[:, hit]
            moved = sum(c[close] * (results[1][3][:, a * i:a * (i + 1)][:, close] - base_stop[:, close]) / step
                        for i, c in enumerate(coefficients))
            stopped[:, active[close]] = at_stop[:, close] + moved
        keep = ~(hit | close)
        if not np.any(keep):
            if stop is not None:
                stopped = closest_points(field, stopped, name, shape)
            return v, stopped
        active = active[keep]
        v[:, active] += change[:, keep]
    fail_at(~(residual[active] <= tol), active, shape, name,
            f"shooting for the geodesic did not converge in {MOST_SHOTS} Newton steps: y is too far from x "
            "(past a conjugate point, or where several geodesics compete) or h is not smooth along the way; "
            "the miss is", residual[active])


def _gauss_newton(jacobian, miss, first, second, longest):
    """The least-squares Newton step Σ c_j e_j with Σ c_j J_j = −miss (J_j columns (3, B)),
    no longer than `longest`, and its coefficients (c_1, c_2)."""
    a, b = jacobian
    aa, ab, bb = dot(a, a), dot(a, b), dot(b, b)
    ra, rb = -dot(a, miss), -dot(b, miss)
    det = aa * bb - ab * ab
    ca = (bb * ra - ab * rb) / det
    cb = (aa * rb - ab * ra) / det
    step = ca * first + cb * second
    shrink = np.minimum(1.0, longest / np.maximum(np.sqrt(dot(step, step)), TINY))
    return step * shrink, (ca * shrink, cb * shrink)
