"""2D drawings as Bézier segments: SVG path data (lines, quadratic and cubic Bézier segments,
elliptical arcs) and an SVG file's shapes, read with the standard library.

A drawing is a list of strokes; a stroke is a list of segments, each its control points (k + 1, 2)
(k = 1 a line, 2 a quadratic, 3 a cubic), end to end, and whether it is closed. An arc becomes
cubic segments of at most 90° each (the usual approximation, radial error below 3e-4 of the
radius). Coordinates are turned y-up (SVG's y runs down the page). Transforms on elements are
applied (matrix, translate, scale, rotate).
"""

import math
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field

import numpy as np

from .errors import ManifoldError

_TOKEN = re.compile(r"[MmLlHhVvCcSsQqTtAaZz]|[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_ARGUMENTS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}


@dataclass
class Stroke:
    segments: list = field(default_factory=list)
    closed: bool = False


def parse_path(data):
    """The strokes of SVG path data `d` (y as written: down the page)."""
    tokens = _TOKEN.findall(data)
    if re.sub(r"[\s,]", "", data) != "".join(tokens):
        bad = re.sub(r"[\s,]", "", _TOKEN.sub(" ", data)).strip()
        raise ManifoldError(f"svg path: cannot read {bad[:20]!r} in {data[:60]!r}")
    strokes, stroke = [], None
    at = start = np.zeros(2)
    last_control, last_command = None, None
    i = 0
    command = None
    while i < len(tokens):
        if tokens[i].isalpha():
            command = tokens[i]
            i += 1
        elif command is None:
            raise ManifoldError(f"svg path: data must start with a command, got {tokens[i]!r}")
        upper = command.upper()
        count = _ARGUMENTS[upper]
        values = [float(t) for t in tokens[i:i + count]]
        if len(values) < count or any(t.isalpha() for t in tokens[i:i + count]):
            raise ManifoldError(f"svg path: command {command} needs {count} numbers")
        i += count
        relative = command.islower() and upper != "Z"
        base = at if relative else np.zeros(2)

        def point(k):
            return base + np.array(values[k:k + 2])

        if upper == "M":
            at = start = point(0)
            stroke = Stroke()
            strokes.append(stroke)
            command = "l" if relative else "L"                  # further pairs are lines
            last_control = None
            last_command = "M"
            continue
        if stroke is None:
            stroke = Stroke()
            strokes.append(stroke)
        if upper == "Z":
            if np.linalg.norm(at - start) > 0:
                stroke.segments.append(np.array([at, start]))
            stroke.closed = True
            at = start
            stroke = None
            last_control, last_command = None, "Z"
            continue
        if upper == "L":
            end = point(0)
            stroke.segments.append(np.array([at, end]))
        elif upper == "H":
            end = np.array([values[0] + (at[0] if relative else 0.0), at[1]])
            stroke.segments.append(np.array([at, end]))
        elif upper == "V":
            end = np.array([at[0], values[0] + (at[1] if relative else 0.0)])
            stroke.segments.append(np.array([at, end]))
        elif upper == "C":
            c1, c2, end = point(0), point(2), point(4)
            stroke.segments.append(np.array([at, c1, c2, end]))
            last_control = c2
        elif upper == "S":
            c1 = 2 * at - last_control if last_command in ("C", "S") else at
            c2, end = point(0), point(2)
            stroke.segments.append(np.array([at, c1, c2, end]))
            last_control = c2
        elif upper == "Q":
            c, end = point(0), point(2)
            stroke.segments.append(np.array([at, c, end]))
            last_control = c
        elif upper == "T":
            c = 2 * at - last_control if last_command in ("Q", "T") else at
            end = point(0)
            stroke.segments.append(np.array([at, c, end]))
            last_control = c
        elif upper == "A":
            end = point(5)
            stroke.segments.extend(arc_segments(at, values[0], values[1], values[2], bool(values[3]),
                                                bool(values[4]), end))
        at = end
        last_command = upper
    return [s for s in strokes if s.segments]


def arc_segments(start, rx, ry, rotation, large, sweep, end):
    """An SVG elliptical arc as cubic Bézier segments of at most 90° (SVG 1.1, appendix F.6)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    rx, ry = abs(rx), abs(ry)
    if rx == 0 or ry == 0 or np.allclose(start, end):
        return [np.array([start, end])] if not np.allclose(start, end) else []
    phi = math.radians(rotation)
    cos, sin = math.cos(phi), math.sin(phi)
    half = (start - end) / 2
    x1, y1 = cos * half[0] + sin * half[1], -sin * half[0] + cos * half[1]
    scale = x1 * x1 / (rx * rx) + y1 * y1 / (ry * ry)
    if scale > 1:
        rx, ry = rx * math.sqrt(scale), ry * math.sqrt(scale)
    numerator = rx * rx * ry * ry - rx * rx * y1 * y1 - ry * ry * x1 * x1
    factor = math.sqrt(max(numerator, 0.0) / (rx * rx * y1 * y1 + ry * ry * x1 * x1))
    if large == sweep:
        factor = -factor
    cx1, cy1 = factor * rx * y1 / ry, -factor * ry * x1 / rx
    centre = np.array([cos * cx1 - sin * cy1, sin * cx1 + cos * cy1]) + (start + end) / 2
    angle = lambda u, v: math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1])
    first = np.array([(x1 - cx1) / rx, (y1 - cy1) / ry])
    second = np.array([(-x1 - cx1) / rx, (-y1 - cy1) / ry])
    theta, delta = angle((1, 0), first), angle(first, second)
    if not sweep and delta > 0:
        delta -= 2 * math.pi
    elif sweep and delta < 0:
        delta += 2 * math.pi
    pieces = max(1, math.ceil(abs(delta) / (math.pi / 2) - 1e-9))
    step = delta / pieces
    k = 4.0 / 3.0 * math.tan(step / 4)

    def on_ellipse(t, derivative=False):
        x, y = (-math.sin(t), math.cos(t)) if derivative else (math.cos(t), math.sin(t))
        x, y = rx * x, ry * y
        offset = np.array([cos * x - sin * y, sin * x + cos * y])
        return offset if derivative else centre + offset

    out = []
    for p in range(pieces):
        a, b = theta + p * step, theta + (p + 1) * step
        p0 = start if p == 0 else on_ellipse(a)
        p3 = end if p == pieces - 1 else on_ellipse(b)
        out.append(np.array([p0, p0 + k * on_ellipse(a, True), p3 - k * on_ellipse(b, True), p3]))
    return out


def _matrix(transform):
    """The 3 × 3 affine matrix of an SVG transform attribute."""
    total = np.eye(3)
    for name, arguments in re.findall(r"(\w+)\s*\(([^)]*)\)", transform or ""):
        v = [float(x) for x in re.split(r"[\s,]+", arguments.strip()) if x]
        m = np.eye(3)
        if name == "matrix" and len(v) == 6:
            m[:2] = [[v[0], v[2], v[4]], [v[1], v[3], v[5]]]
        elif name == "translate":
            m[:2, 2] = [v[0], v[1] if len(v) > 1 else 0.0]
        elif name == "scale":
            m[0, 0], m[1, 1] = v[0], v[1] if len(v) > 1 else v[0]
        elif name == "rotate":
            a = math.radians(v[0])
            r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
            if len(v) == 3:
                shift = np.eye(3)
                shift[:2, 2] = v[1:]
                back = np.eye(3)
                back[:2, 2] = [-v[1], -v[2]]
                r = shift @ r @ back
            m = r
        else:
            raise ManifoldError(f"svg: transform {name}({arguments}) is not supported")
        total = total @ m
    return total


def _shape_path(element, tag):
    """Path data for the basic shapes."""
    get = lambda name, default=0.0: float(element.get(name, default))
    if tag == "path":
        return element.get("d", "")
    if tag == "line":
        return f"M {get('x1')} {get('y1')} L {get('x2')} {get('y2')}"
    if tag in ("polyline", "polygon"):
        numbers = [float(x) for x in re.split(r"[\s,]+", element.get("points", "").strip()) if x]
        pairs = [f"{numbers[i]} {numbers[i + 1]}" for i in range(0, len(numbers) - 1, 2)]
        return ("M " + " L ".join(pairs) + (" Z" if tag == "polygon" else "")) if pairs else ""
    if tag == "rect":
        x, y, w, h = get("x"), get("y"), get("width"), get("height")
        return f"M {x} {y} H {x + w} V {y + h} H {x} Z"
    if tag in ("circle", "ellipse"):
        cx, cy = get("cx"), get("cy")
        rx = get("r") if tag == "circle" else get("rx")
        ry = get("r") if tag == "circle" else get("ry")
        return f"M {cx + rx} {cy} A {rx} {ry} 0 1 1 {cx - rx} {cy} A {rx} {ry} 0 1 1 {cx + rx} {cy} Z"
    return ""


def read_svg(text):
    """The strokes of an SVG document's paths and basic shapes, y up, transforms applied."""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise ManifoldError(f"svg: not an SVG document ({error})") from None
    strokes = []

    def walk(element, matrix):
        matrix = matrix @ _matrix(element.get("transform"))
        tag = element.tag.rsplit("}", 1)[-1]
        data = _shape_path(element, tag)
        for stroke in parse_path(data) if data else []:
            stroke.segments = [(np.c_[s, np.ones(len(s))] @ matrix.T)[:, :2] * [1.0, -1.0] for s in stroke.segments]
            strokes.append(stroke)
        for child in element:
            walk(child, matrix)

    walk(root, np.eye(3))
    if not strokes:
        raise ManifoldError("svg: no paths or shapes in the document")
    return strokes


def flip_y(strokes):
    """Strokes of path data read as written, turned y-up."""
    for stroke in strokes:
        stroke.segments = [s * [1.0, -1.0] for s in stroke.segments]
    return strokes


def bounds(strokes):
    """(lower corner (2,), upper corner (2,)) of every control point of the strokes."""
    points = np.concatenate([s for stroke in strokes for s in stroke.segments])
    return points.min(axis=0), points.max(axis=0)
