"""h from a user's expression in x, y, z ("x**2 + y**2/4 + z**2 - 1"), evaluated with numpy.

The text is parsed, not trusted: only numbers, the names x, y, z, pi, e and the numpy functions
of ALLOWED_FUNCTIONS, arithmetic, comparisons (for `where`) and calls of those functions by name
pass; attributes, subscripts, lambdas, comprehensions and every other name are refused before
anything runs, and the compiled expression runs with no builtins. Its gradient comes from central
differences unless expressions for the three partial derivatives are given.
"""

import ast

import numpy as np

from ..errors import ManifoldError
from .functions import CallableFunction

#: The numpy functions an expression may call, by the names it calls them.
ALLOWED_FUNCTIONS = {name: getattr(np, name) for name in (
    "sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh",
    "exp", "log", "log10", "sqrt", "cbrt", "abs", "hypot", "minimum", "maximum", "where", "clip",
    "sign", "square")}

CONSTANTS = {"pi": np.pi, "e": np.e}
VARIABLES = ("x", "y", "z")

_ALLOWED_NODES = (ast.Expression, ast.BinOp, ast.UnaryOp, ast.Compare, ast.Call, ast.Name, ast.Load,
                  ast.Constant, ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.Mod, ast.USub, ast.UAdd,
                  ast.Lt, ast.LtE, ast.Gt, ast.GtE, ast.IfExp)


def compile_expression(text, name="expression"):
    """A function of (x, y, z) arrays for `text`; raises ManifoldError naming what is not allowed."""
    if not isinstance(text, str) or not text.strip():
        raise ManifoldError(f"{name}: expected an expression in x, y, z, got {text!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as error:
        raise ManifoldError(f"{name}: not a valid expression ({error.msg} at column {error.offset})") from None
    known = set(VARIABLES) | set(CONSTANTS) | set(ALLOWED_FUNCTIONS)
    for node in ast.walk(tree):
        if isinstance(node, ast.IfExp):
            raise ManifoldError(f"{name}: use where(condition, a, b) instead of 'a if condition else b'")
        if not isinstance(node, _ALLOWED_NODES):
            raise ManifoldError(f"{name}: {type(node).__name__.lower()} is not allowed in an expression "
                                f"(only numbers, x, y, z, pi, e, arithmetic and the functions "
                                f"{', '.join(sorted(ALLOWED_FUNCTIONS))})")
        if isinstance(node, ast.Constant) and not isinstance(node.value, (int, float)):
            raise ManifoldError(f"{name}: only numbers may appear as constants, got {node.value!r}")
        if isinstance(node, ast.Name) and node.id not in known:
            raise ManifoldError(f"{name}: unknown name '{node.id}' (use x, y, z, pi, e and the functions "
                                f"{', '.join(sorted(ALLOWED_FUNCTIONS))})")
        if isinstance(node, ast.Call):
            if not isinstance(node.func, ast.Name) or node.func.id not in ALLOWED_FUNCTIONS:
                raise ManifoldError(f"{name}: only the functions {', '.join(sorted(ALLOWED_FUNCTIONS))} "
                                    "may be called")
            if node.keywords:
                raise ManifoldError(f"{name}: functions take positional arguments only")
    code = compile(tree, f"<{name}>", "eval")
    namespace = {"__builtins__": {}, **CONSTANTS, **ALLOWED_FUNCTIONS}

    def evaluate(x, y, z):
        with np.errstate(all="ignore"):
            try:
                return eval(code, namespace, {"x": x, "y": y, "z": z})   # checked above: numpy only
            except (ArithmeticError, TypeError, ValueError) as error:
                raise ManifoldError(f"{name}: could not be evaluated ({error})") from None

    return evaluate


def _partials(gradient):
    """One function of (x, y, z) giving the three partial derivatives from their expressions."""
    if isinstance(gradient, str) or len(gradient) != 3:
        raise ManifoldError("gradient: expected three expressions, for ∂h/∂x, ∂h/∂y and ∂h/∂z")
    parts = [compile_expression(g, f"gradient[{i}]") for i, g in enumerate(gradient)]

    def partials(x, y, z):
        return [part(x, y, z) for part in parts]

    return partials


def expression(text, *, bounds, feature_size, value_scale=1.0, gradient=None):
    """The implicit function h(x, y, z) = `text` (zero set: the surface; see compile_expression).

    bounds: the box (2, 3) that holds the surface; feature_size: a length at most its smallest
    radius of curvature, roughly; gradient: optionally three expressions for ∂h/∂x, ∂h/∂y, ∂h/∂z
    (by central differences otherwise)."""
    value = compile_expression(text)
    return CallableFunction(value, None if gradient is None else _partials(gradient), bounds=bounds, feature_size=feature_size,
                            value_scale=value_scale, name=f"h = {text.strip()}")
