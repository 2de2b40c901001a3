"""Input validation shared by every space: one error type, messages that name the input."""

import numpy as np


class ManifoldError(ValueError):
    """Raised for input that has no well-defined answer; the message names the input and the
    broken condition. `index` is the index tuple of the first offending entry when one is known
    (the de Casteljau engine uses it to say which parameter failed)."""

    def __init__(self, message, index=None):
        super().__init__(message)
        self.index = index


class Interrupted(Exception):
    """Raised when the caller asked long work to stop (see MeshSurface.should_stop): not an
    error of the input; the same call made again gives the answer."""


def as_float_array(value, name):
    """`value` as a float64 array; raises if it is not numeric, complex or not finite."""
    try:
        array = np.asarray(value)
        if np.iscomplexobj(array):
            raise ManifoldError(f"{name}: complex numbers (dtype {array.dtype}) are not coordinates of a "
                                "real manifold; pass the real part if that is what is meant")
        array = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ManifoldError):
            raise
        raise ManifoldError(f"{name}: not a numeric array ({exc})") from None
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        raise ManifoldError(f"{name}: contains NaN or inf (first at index {tuple(int(i) for i in bad)})")
    return array


def as_count(value, name, low, high=None):
    """`value` as an int in [low, high]; raises unless it is a whole number there (2.0 is 2; 2.5,
    NaN, strings and booleans are refused rather than truncated or cast)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ManifoldError(f"{name}: expected a whole number, got {value!r}")
    if not (np.isfinite(value) and float(value) == int(value)):
        raise ManifoldError(f"{name}: expected a whole number, got {value!r}")
    count = int(value)
    if count < low or (high is not None and count > high):
        bounds = f"between {low} and {high}" if high is not None else f"at least {low}"
        raise ManifoldError(f"{name}: must be {bounds}, got {count}")
    return count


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
    raise ManifoldError(f"{where}: {condition}{got}", index)
