"""Small array helpers shared by the numpy physics modules (shapes, scalars, angles)."""

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def as_vec3(x, name):
    """Return ``x`` as a float ndarray of shape (3,) or (3, ...), or raise ValueError."""
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0 or arr.shape[0] != 3:
        raise ValueError(f"{name} must have shape (3,) or (3, N); got shape {arr.shape}")
    return arr


def out(x):
    """Return a 0-d array as a Python float and anything else unchanged."""
    arr = np.asarray(x)
    return float(arr) if arr.ndim == 0 else arr


def wrap_two_pi(angle_rad):
    """Wrap to [0, 2 pi); np.mod alone can round a tiny negative angle up to exactly 2 pi."""
    wrapped = np.mod(angle_rad, TWO_PI)
    return np.where(wrapped >= TWO_PI, 0.0, wrapped)


def frozen(values, factor: float = 1.0) -> np.ndarray:
    """``values`` as a float64 ndarray times ``factor``, read-only (a table's columns)."""
    out = np.asarray(values, dtype=np.float64) * factor
    out.setflags(write=False)
    return out
