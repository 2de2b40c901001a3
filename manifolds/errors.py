"""Input validation shared by every space: one error type, messages that name the input."""

import numpy as np


class ManifoldError(ValueError):
    """Raised for input that has no well-defined answer; the message names the input and the
    broken condition."""


class Interrupted(Exception):
    """Raised when the caller asked long work to stop (see MeshSurface.should_stop): not an
    error of the input; the same call made again gives the answer."""


def as_float_array(value, name):
    """`value` as a float64 array; raises if it is not numeric or not finite."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ManifoldError(f"{name}: not a numeric array ({exc})") from None
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ManifoldError(f"{name}: contains NaN or inf (first at index {tuple(int(i) for i in bad)})")
    return array


def check_trailing_shape(array, point_shape, name, space_name):
    """Raise unless `array` ends with `point_shape` (a point of `space_name`)."""
    k = len(point_shape)
    if array.ndim < k or tuple(array.shape[array.ndim - k:]) != tuple(point_shape):
        raise ManifoldError(
            f"{name}: shape {array.shape} does not end with {tuple(point_shape)}, "
            f"the shape of a point of {space_name}")


def first_index(mask):
    """Index tuple of the first True entry of `mask` (for error messages)."""
    return tuple(int(i) for i in np.argwhere(mask)[0])


def fail_where(mask, name, condition, values=None):
    """Raise a ManifoldError naming the first entry of `name` where `mask` holds."""
    if not np.any(mask):
        return
    index = first_index(mask)
    where = f"{name}[{', '.join(map(str, index))}]" if index else name
    got = ""
    if values is not None:
        value = float(np.broadcast_to(values, np.shape(mask))[index])
        got = f" (got {value:.6g})" if np.isfinite(value) else ""
    raise ManifoldError(f"{where}: {condition}{got}")
