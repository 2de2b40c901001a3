"""2D drawings as Bézier segments: SVG path data (lines, quadratic and cubic Bézier segments,
elliptical arcs) and an SVG file's shapes, read with the standard library.

A drawing is a list of strokes; a stroke is a list of segments, each its control points (k + 1, 2)
(k = 1 a line, 2 a quadratic, 3 a cubic), end to end, and whether it is closed. An arc becomes
cubic segments of at most 90° each (the usual approximation, radial error below 3e-4 of the
radius). Coordinates are turned y-up (SVG's y runs down the page). Transforms on elements are
applied (matrix, translate, scale, rotate, skewX, skewY); lengths may carry absolute units (px, in,
cm, mm, pt, pc), and what SVG does not draw (definitions, clip paths, masks, markers, symbols, and
elements with display none) is left out.
"""

import math
import re
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field

import numpy as np

from .errors import ManifoldError

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_COMMANDS = "MmLlHhVvCcSsQqTtAaZz"
_SEPARATORS = re.compile(r"[\s,]*")
_ARGUMENTS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
#: An arc's two flags are single digits, which minified path data writes with no separator.
_ARC_FLAGS = (3, 4)
#: User units (CSS pixels) per absolute unit.
_UNITS = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4, "pt": 96.0 / 72.0, "pc": 16.0}
#: Elements whose content SVG does not draw where it stands.
_NOT_DRAWN = {"defs", "clipPath", "mask", "marker", "symbol", "pattern", "title", "desc", "metadata", "style",
              "linearGradient", "radialGradient", "filter"}


def _tokens(data):
    """The commands and numbers of path data, in order (an arc's flags read one digit each)."""
    tokens, position, command, argument = [], 0, None, 0
    while True:
        position = _SEPARATORS.match(data, position).end()
        if position >= len(data):
            return tokens
        if data[position] in _COMMANDS:
            command, argument = data[position], 0
            tokens.append(command)
            position += 1
            continue
        flag = command is not None and command in "Aa" and argument % 7 in _ARC_FLAGS
        if flag and data[position] in "01":
            tokens.append(data[position])
            position += 1
        else:
            number = _NUMBER.match(data, position)
            if number is None:
                raise ManifoldError(f"svg path: cannot read {data[position:position + 20]!r} in {data[:60]!r}")
            tokens.append(number.group())
            position = number.end()
        argument += 1


@dataclass
class Stroke:
    segments: list = field(default_factory=list)
    closed: bool = False


def parse_path(data):
    """The strokes of SVG path data `d` (y as written: down the page)."""
    tokens = _tokens(data)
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
        if len(tokens) < i + count or any(t.isalpha() for t in tokens[i:i + count]):
            raise ManifoldError(f"svg path: command {command} needs {count} numbers")
        values = [float(t) for t in tokens[i:i + count]]
        if not all(math.isfinite(v) for v in values):
            raise ManifoldError(f"svg path: a number of command {command} is too large ({tokens[i:i + count]})")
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
    found = re.findall(r"(\w+)\s*\(([^)]*)\)", transform or "")
    if re.sub(r"(\w+)\s*\(([^)]*)\)|[\s,]", "", transform or ""):
        raise ManifoldError(f"svg: cannot read the transform {transform!r}")
    for name, arguments in found:
        try:
            v = [float(x) for x in re.split(r"[\s,]+", arguments.strip()) if x]
        except ValueError:
            raise ManifoldError(f"svg: cannot read the transform {name}({arguments})") from None
        m = np.eye(3)
        if name == "matrix" and len(v) == 6:
            m[:2] = [[v[0], v[2], v[4]], [v[1], v[3], v[5]]]
        elif name == "translate" and len(v) in (1, 2):
            m[:2, 2] = [v[0], v[1] if len(v) > 1 else 0.0]
        elif name == "scale" and len(v) in (1, 2):
            m[0, 0], m[1, 1] = v[0], v[1] if len(v) > 1 else v[0]
        elif name == "rotate" and len(v) in (1, 3):
            a = math.radians(v[0])
            r = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
            if len(v) == 3:
                shift = np.eye(3)
                shift[:2, 2] = v[1:]
                back = np.eye(3)
                back[:2, 2] = [-v[1], -v[2]]
                r = shift @ r @ back
            m = r
        elif name in ("skewX", "skewY") and len(v) == 1:
            m[(0, 1) if name == "skewX" else (1, 0)] = math.tan(math.radians(v[0]))
        else:
            raise ManifoldError(f"svg: transform {name}({arguments}) is not supported")
        total = total @ m
    if not np.all(np.isfinite(total)):
        raise ManifoldError(f"svg: the transform {transform!r} is too large")
    return total


def _length(text, name):
    """An SVG length in user units: a number with an absolute unit or none."""
    found = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([a-z]*)\s*", str(text))
    if found is None or found.group(2) not in _UNITS:
        raise ManifoldError(f"svg: cannot read the length {name}={text!r} (a number, with px, in, cm, mm, pt or pc)")
    value = float(found.group(1)) * _UNITS[found.group(2)]
    if not math.isfinite(value):
        raise ManifoldError(f"svg: the length {name}={text!r} is too large")
    return value


def _shape_path(element, tag):
    """Path data for the basic shapes."""
    get = lambda name, default=0.0: _length(element.get(name, default), name)
    if tag == "path":
        return element.get("d", "")
    if tag == "line":
        return f"M {get('x1')} {get('y1')} L {get('x2')} {get('y2')}"
    if tag in ("polyline", "polygon"):
        try:
            numbers = [float(x) for x in re.split(r"[\s,]+", element.get("points", "").strip()) if x]
        except ValueError:
            raise ManifoldError(f"svg: cannot read the points of a {tag}") from None
        pairs = [f"{numbers[i]} {numbers[i + 1]}" for i in range(0, len(numbers) - 1, 2)]
        return ("M " + " L ".join(pairs) + (" Z" if tag == "polygon" else "")) if pairs else ""
    if tag == "rect":
        x, y, w, h = get("x"), get("y"), get("width"), get("height")
        rx = get("rx") if element.get("rx") is not None else (get("ry") if element.get("ry") is not None else 0.0)
        ry = get("ry") if element.get("ry") is not None else rx
        rx, ry = min(abs(rx), w / 2), min(abs(ry), h / 2)
        if rx > 0 and ry > 0:                                       # rounded corners: quarter ellipses
            arc = f"A {rx} {ry} 0 0 1"
            return (f"M {x + rx} {y} H {x + w - rx} {arc} {x + w} {y + ry} V {y + h - ry} {arc} {x + w - rx} {y + h} "
                    f"H {x + rx} {arc} {x} {y + h - ry} V {y + ry} {arc} {x + rx} {y} Z")
        return f"M {x} {y} H {x + w} V {y + h} H {x} Z"
    if tag in ("circle", "ellipse"):
        cx, cy = get("cx"), get("cy")
        rx = get("r") if tag == "circle" else get("rx")
        ry = get("r") if tag == "circle" else get("ry")
        return f"M {cx + rx} {cy} A {rx} {ry} 0 1 1 {cx - rx} {cy} A {rx} {ry} 0 1 1 {cx + rx} {cy} Z"
    return ""


def _hidden(element):
    """Whether SVG draws nothing of the element (display none, as an attribute or a style)."""
    style = {key.strip(): value.strip() for key, _, value in
             (item.partition(":") for item in element.get("style", "").split(";")) if key.strip()}
    return element.get("display", "").strip() == "none" or style.get("display") == "none"


def read_svg(text):
    """The strokes of an SVG document's paths and basic shapes (text, or the file's bytes, in the
    encoding it declares), y up, transforms applied."""
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        raise ManifoldError(f"svg: not an SVG document ({error})") from None
    strokes = []

    def walk(element, matrix):
        tag = element.tag.rsplit("}", 1)[-1] if isinstance(element.tag, str) else ""
        if tag in _NOT_DRAWN or _hidden(element):
            return
        matrix = matrix @ _matrix(element.get("transform"))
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
