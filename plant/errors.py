"""The project's exception hierarchy and the input checks that raise it.

Every error the bench raises on bad input derives from :class:`BenchError`; the ones about values also
derive from :class:`ValueError`, so ``except ValueError`` keeps working for callers who do not know the
project (the python-can habit: ``CanTimeoutError(CanError, TimeoutError)``). Messages name the parameter,
the value received and what was expected.
"""
from __future__ import annotations

import numpy as np


class BenchError(Exception):
    """Root of every error raised by plant/, controller/ and bench/."""


class ParameterError(BenchError, ValueError):
    """A parameter is missing, not finite, or outside its allowed range."""


class ShapeError(ParameterError):
    """Arrays that must broadcast together do not."""


class ConvergenceError(BenchError, ArithmeticError):
    """An iterative solver did not reach its tolerance."""


def as_float_array(name: str, value: object) -> np.ndarray:
    """Return ``value`` as a float array, refusing NaN and infinities with a message naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise ParameterError(f"{name}: expected a number or an array of numbers, got {value!r}") from err
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].ravel()[0] if arr.ndim else arr
        raise ParameterError(f"{name}: expected finite values, got {float(bad)!r}")
    return arr


def check_range(name: str, value: object, low: float | None = None, high: float | None = None,
                *, low_inclusive: bool = True, high_inclusive: bool = True, unit: str = "") -> np.ndarray:
    """Check ``low <= value <= high`` element-wise (bounds optional) and return the float array.

    The error names the parameter, the first offending value and the allowed range, e.g.
    ``normal_load: expected > 0 N, got -3.0``.
    """
    arr = as_float_array(name, value)
    u = f" {unit}" if unit else ""
    if low is not None:
        bad = arr < low if low_inclusive else arr <= low
        if np.any(bad):
            op = ">=" if low_inclusive else ">"
            rng = f"{op} {low:g}{u}" if high is None else f"in [{low:g}, {high:g}]{u}"
            raise ParameterError(f"{name}: expected {rng}, got {float(arr[bad].ravel()[0])!r}")
    if high is not None:
        bad = arr > high if high_inclusive else arr >= high
        if np.any(bad):
            op = "<=" if high_inclusive else "<"
            rng = f"{op} {high:g}{u}" if low is None else f"in [{low:g}, {high:g}]{u}"
            raise ParameterError(f"{name}: expected {rng}, got {float(arr[bad].ravel()[0])!r}")
    return arr


def check_positive(name: str, value: object, unit: str = "") -> np.ndarray:
    """Check ``value > 0`` element-wise."""
    return check_range(name, value, 0.0, low_inclusive=False, unit=unit)


def broadcast(**arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    """Broadcast the named arrays together or raise :class:`ShapeError` naming them and their shapes."""
    try:
        return tuple(np.broadcast_arrays(*arrays.values()))
    except ValueError as err:
        shapes = ", ".join(f"{k} {np.shape(v)}" for k, v in arrays.items())
        raise ShapeError(f"arrays of incompatible shapes: {shapes}; expected shapes that broadcast") from err
