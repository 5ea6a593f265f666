"""Validation of user-facing values, in one place.

Every public entry point checks its arguments with these helpers, so a bad
value gets the same clear :class:`InputError` naming the argument wherever
it enters.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from abstraction.errors import InputError

__all__ = ["check_box", "check_point", "check_whole_number", "check_seed"]


def check_whole_number(value: Any, name: str, minimum: int = 1) -> int:
    """A whole number of at least ``minimum`` (a bool is not a number).

    Parameters
    ----------
    value : object
        The value to check.
    name : str
        The argument's name, for the message.
    minimum : int
        The least value accepted.

    Returns
    -------
    int

    Raises
    ------
    InputError
        When ``value`` is not a whole number or is below ``minimum``.

    Examples
    --------
    >>> check_whole_number(3, "period")
    3
    >>> check_whole_number(True, "period")
    Traceback (most recent call last):
    ...
    abstraction.errors.InputError: period must be a whole number, got True
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"{name} must be a whole number, got {value!r}")
    if value < minimum:
        raise InputError(f"{name} must be at least {minimum}, got {value}")
    return int(value)


def check_seed(seed: Any, name: str = "seed") -> int | None:
    """A seed for ``np.random.default_rng``: None or a whole number >= 0.

    Parameters
    ----------
    seed : object
        The value to check.
    name : str
        The argument's name, for the message.

    Returns
    -------
    int or None

    Raises
    ------
    InputError
        For anything else (a negative number, a string, a float, a bool).

    Examples
    --------
    >>> check_seed(None), check_seed(7)
    (None, 7)
    """
    if seed is None:
        return None
    return check_whole_number(seed, name, minimum=0)


def _finite_array(value: Any, name: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers, got {value!r}") from None
    if shape is not None and arr.shape != shape:
        raise InputError(f"{name} must have shape {shape}, got {arr.shape}: {value!r}")
    if not np.isfinite(arr).all():
        raise InputError(f"{name} must be finite (no NaN or inf), got {value!r}")
    return arr


def check_box(box: Any, ndim: int, name: str = "box") -> np.ndarray:
    """Validate an axis-aligned box given per axis as ``[lo, hi]`` pairs.

    Parameters
    ----------
    box : array-like
        A box, one [lo, hi] pair per axis.
    ndim : int
        The world's dimension (2 or 3).
    name : str
        For the message.

    Returns
    -------
    float[ndim, 2]

    Raises
    ------
    InputError
        When the box is malformed, not finite, empty or inverted.

    Examples
    --------
    >>> check_box([[0, 1], [2, 3]], 2).tolist()
    [[0.0, 1.0], [2.0, 3.0]]
    """
    arr = _finite_array(box, name)
    if arr.shape != (ndim, 2):
        raise InputError(f"{name} must be {ndim} [lo, hi] pairs (shape ({ndim}, 2)), got shape {arr.shape}")
    bad = np.flatnonzero(arr[:, 0] >= arr[:, 1])
    if bad.size:
        axis = int(bad[0])
        raise InputError(
            f"{name} is empty or inverted on axis {axis}: lo = {arr[axis, 0]} is not below hi = {arr[axis, 1]}"
        )
    return arr


def check_point(point: Any, ndim: int, name: str = "point") -> np.ndarray:
    """Validate a point of ``ndim`` finite coordinates.

    Parameters
    ----------
    point : array-like
        A point (metres).
    ndim : int
        The world's dimension (2 or 3).
    name : str
        For the message.

    Returns
    -------
    float[ndim]

    Raises
    ------
    InputError
        When the point is not ``ndim`` finite numbers.

    Examples
    --------
    >>> check_point([1, 2], 2).tolist()
    [1.0, 2.0]
    """
    return _finite_array(point, name, (ndim,))
