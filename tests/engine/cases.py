"""The basic functions under test, with control points close enough for each and a group action
that should commute with it (Theorem 8 a). Every generator is seeded."""

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

import manifolds as mf
from manifolds.linalg import hat, so3_exp


def rotation_about(axis, angle):
    axis = np.asarray(axis, float)
    return so3_exp(hat(angle * axis / np.linalg.norm(axis)))


@dataclass
class Case:
    name: str
    phi: mf.BasicFunction
    spread: float = 0.5                  # tangent length of control points around a base point
    act: Optional[Callable] = None       # act(rng) -> (function x -> h x)
    segmenting: bool = True              # control points on a segment give that segment
    ambient_g: bool = True               # tangent_to_ambient(x, g) is the velocity of Φ at 0
    base: Optional[Callable] = None      # base point generator (rng) -> point
    extra: dict = field(default_factory=dict)

    @property
    def space(self):
        return self.phi.space

    def controls(self, rng, count=4, batch=()):
        space = self.space
        base = self.base(rng) if self.base else space.random(rng)
        base = np.broadcast_to(base, tuple(batch) + (count,) + space.point_shape)
        if isinstance(space, mf.InvertibleMatrices):
            return base + self.spread * rng.normal(size=base.shape)
        return space.exp(base, space.random_tangent(rng, base, self.spread))


def _rotate_sphere(rng):
    r = mf.Rotations().random(rng)
    return lambda x: x @ r.T


def _rotate_s3(rng):
    q, _ = np.linalg.qr(rng.normal(size=(4, 4)))
    return lambda x: x @ q.T


def _rotate_about_pole(rng):
    r = rotation_about([0, 0, 1], rng.uniform(0, 2 * np.pi))
    return lambda x: x @ r.T


def _left_translate(space):
    def act(rng):
        h = space.random(rng)
        return lambda x: h @ x
    return act


def _congruence(rng):
    a = np.eye(3) + 0.5 * rng.normal(size=(3, 3))
    return lambda x: a @ x @ a.T


def _two_sided(rng):
    a, b = (np.eye(3) + 0.3 * rng.normal(size=(3, 3)) for _ in range(2))
    return lambda x: a @ x @ b


def _rigid_euclidean(rng):
    r, b = mf.Rotations().random(rng), rng.normal(size=3)
    return lambda x: x @ r.T + b


def _scale(rng):
    a = np.exp(rng.normal())
    return lambda x: a * x


def _product_action(product):
    def act(rng):
        move, scale, turn = _rigid_euclidean(rng), _scale(rng), _rotate_sphere(rng)
        return lambda x: product.join([f(p) for f, p in zip((move, scale, turn), product.split(x))])
    return act


def _away_from_north_pole(rng):
    x = mf.Sphere(2).random(rng)
    return x * np.array([1, 1, -1]) if x[2] > 0 else x


S2, S3, R3, R2 = mf.Sphere(2), mf.Sphere(3), mf.Euclidean(3), mf.Euclidean(2)
SO3, SE3, SPD3, SPD2, RPLUS = mf.Rotations(), mf.RigidMotions(), mf.SPD(3), mf.SPD(2), mf.PositiveReals()
SE3_PRODUCT = mf.RigidMotions("product")
GL3 = mf.InvertibleMatrices(3)
CANAL = mf.Product(mf.Euclidean(3), mf.PositiveReals(), mf.Sphere(2))

CASES = [
    Case("R3 linear", R3.geodesic, 1.0, _rigid_euclidean),
    Case("R2 half circle", R2.half_circle, 1.0, None, segmenting=False),
    Case("S2 geodesic", S2.geodesic, 0.6, _rotate_sphere),
    Case("S3 geodesic", S3.geodesic, 0.6, _rotate_s3),
    Case("S2 tangent projection", S2.tangent_projection, 0.35, _rotate_sphere),
    Case("S2 stereographic", S2.stereographic_segment, 0.5, _rotate_about_pole, ambient_g=False,
         base=_away_from_north_pole),
    Case("SO3 geodesic", SO3.geodesic, 0.7, _left_translate(SO3)),
    Case("SO3 Cayley", SO3.cayley, 0.7, _left_translate(SO3)),
    Case("SO3 projected chord", SO3.projected_chord, 0.5, _left_translate(SO3), segmenting=False,
         ambient_g=False),
    Case("SE3 geodesic", SE3.geodesic, 0.7, _left_translate(SE3)),
    # Cayley's rotation runs at its own rate against the linear translation: the segment from a
    # point of L(x, z) to z leaves L(x, z), so these dynamical Φ are not segmenting
    Case("SE3 Cayley", SE3.cayley, 0.7, _left_translate(SE3), segmenting=False),
    Case("SO3xR3 geodesic", SE3_PRODUCT.geodesic, 0.7, _left_translate(SE3_PRODUCT)),
    Case("SO3xR3 Cayley", SE3_PRODUCT.cayley, 0.7, _left_translate(SE3_PRODUCT), segmenting=False),
    Case("SE3 projected chord", SE3.projected_chord, 0.5, _left_translate(SE3), segmenting=False,
         ambient_g=False),
    Case("SPD3 geodesic", SPD3.geodesic, 0.6, _congruence),
    Case("SPD2 geodesic", SPD2.geodesic, 0.6, None),
    Case("R+ geodesic", RPLUS.geodesic, 0.8, _scale),
    Case("GL3 rational", GL3.rational, 0.2, _two_sided, ambient_g=False),
    Case("GL3 rational symmetric", GL3.rational_symmetric, 0.2, _two_sided, ambient_g=False),
    Case("R3xR+xS2 geodesic", CANAL.geodesic, 0.5, _product_action(CANAL)),
]

BY_NAME = {case.name: case for case in CASES}
