"""The input checks the public functions share, and the memory limit of one call.

Every refusal says "<name> must be <what is allowed>, got <value>". A value out of range
or of the wrong kind raises ValueError (a number given as a string included, as
everywhere in the package); an object of the wrong class where a Scenario, a learner, a
frame or a function is expected raises TypeError.
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence

import numpy as np

MEMORY_LIMIT = 2**30
"""Bytes of working arrays one call may allocate (1 GiB). A call that would need more is
refused, before allocating, with the memory it would need; assign
`balking.model.checks.MEMORY_LIMIT` to allow more."""


def is_int(value) -> bool:
    """Whether `value` is an integer that is not a bool.

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    bool
        True for a Python or numpy integer, False for a bool or anything else.
    """
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_real(value) -> bool:
    """Whether `value` is a real number that is not a bool.

    Parameters
    ----------
    value : object
        Any value.

    Returns
    -------
    bool
        True for an integer or a float (NaN included: the range checks refuse it).
    """
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def require(ok: bool, name: str, allowed: str, value) -> None:
    """Refuse `value` unless `ok`, in the package's form of refusal.

    Parameters
    ----------
    ok : bool
        Whether the value is allowed.
    name : str
        The argument's name.
    allowed : str
        What the argument allows, as in "<name> must be <allowed>".
    value : object
        The value given, shown by its repr.

    Raises
    ------
    ValueError
        "<name> must be <allowed>, got <value>", if not `ok`.
    """
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {value!r}")


def _num(x: float) -> str:
    """A bound as written in a message: 1e-9, 1e9, 0, 1, 0.5."""
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e").replace("e+", "e")


def check_real(name: str, value, low: float, high: float, *, what: str = "a number",
                open_low: bool = False, open_high: bool = False, note: str = "") -> float:
    """`value` as a float, checked to be a real number in an interval.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    low, high : float
        The interval's bounds.
    what : str, default "a number"
        What the value is, for the message ("<name> must be <what> in [low, high]").
    open_low, open_high : bool, default False
        Whether the bound is excluded.
    note : str, default ""
        Text after the interval in the message.

    Returns
    -------
    float
        `value` as a float.

    Raises
    ------
    ValueError
        If `value` is not a real number (a bool or a string is not), is NaN, or lies
        outside the interval.

    Examples
    --------
    >>> check_real("p", 0.5, 0.0, 1.0, what="a probability")
    0.5
    >>> check_real("p", 1.5, 0.0, 1.0, what="a probability")
    Traceback (most recent call last):
    ...
    ValueError: p must be a probability in [0, 1], got 1.5
    """
    if not (is_real(value) and (low < value if open_low else low <= value)
            and (value < high if open_high else value <= high)):
        interval = (f"{'(' if open_low else '['}{_num(low)}, {_num(high)}"
                    f"{')' if open_high else ']'}")
        raise ValueError(f"{name} must be {what} in {interval}{note}, got {value!r}")
    return float(value)


def check_int(name: str, value, low: int, high: int | None = None) -> int:
    """`value` as an int, checked to be an integer (not a bool) in a range.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    low : int
        The smallest value allowed.
    high : int, optional
        The largest value allowed; no upper bound if None.

    Returns
    -------
    int
        `value` as a Python int.

    Raises
    ------
    ValueError
        If `value` is not an integer, is a bool, or lies outside [low, high].
    """
    if not ((type(value) is int or is_int(value)) and low <= value
            and (high is None or value <= high)):
        allowed = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be an integer {allowed}, got {value!r}")
    return int(value)


def check_choice(name: str, value, choices: Sequence[str]) -> str:
    """`value`, checked to be one of the strings `choices`.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    choices : sequence of str
        The values allowed.

    Returns
    -------
    str
        `value`.

    Raises
    ------
    ValueError
        If `value` is not one of `choices`.
    """
    require(isinstance(value, str) and value in choices, name, f"one of {tuple(choices)}",
             value)
    return value


def as_tuple(name: str, value, allowed: str) -> tuple:
    """A sequence (a list, a tuple, a 1-D array; not a string) as a tuple.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to convert.
    allowed : str
        What the argument allows, for the message.

    Returns
    -------
    tuple
        The items of `value`.

    Raises
    ------
    ValueError
        If `value` is a string, bytes, a multi-dimensional array or not a sequence.
    """
    ok = (isinstance(value, Sequence) and not isinstance(value, (str, bytes))
          or isinstance(value, np.ndarray) and value.ndim == 1)
    require(ok, name, allowed, value)
    return tuple(value)


def as_floats(name: str, value, allowed: str) -> np.ndarray:
    """`value` as an array of floats.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : array_like
        The numbers to convert.
    allowed : str
        What the argument allows, for the message.

    Returns
    -------
    numpy.ndarray
        `value` as floats, of its shape.

    Raises
    ------
    ValueError
        If `value` is not numbers (``numpy.asarray(value, dtype=float)`` fails).
    """
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {allowed}, got {value!r}") from None


def check_probabilities(name: str, table: np.ndarray) -> None:
    """Refuse an array that holds anything but probabilities.

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    table : numpy.ndarray
        Floats (`as_floats`).

    Raises
    ------
    ValueError
        If some entry is outside [0, 1] or NaN.
    """
    if not np.all((table >= 0) & (table <= 1)):
        raise ValueError(f"{name} must hold probabilities in [0, 1]")


_UNITS = ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")


def _size(nbytes: int) -> str:
    """A memory size in binary units (512 bytes, 1 GiB, 7.28 TiB); beyond, its power of ten."""
    for power, unit in enumerate(_UNITS):
        if nbytes < 1024 ** (power + 1):
            return f"{nbytes / 1024**power:.3g} {unit}"
    return f"{int_text(nbytes)} bytes"


def int_text(n: int) -> str:
    """An integer as written in a message.

    Parameters
    ----------
    n : int
        The integer.

    Returns
    -------
    str
        `n` in full up to 15 digits, then rounded to 3 digits (2.7e+16); beyond the range
        of floats, its power of ten ("about 1e400").

    Examples
    --------
    >>> int_text(123), int_text(27 * 10**15), int_text(10**400)
    ('123', '2.7e+16', 'about 1e400')
    """
    digits = str(int(n))
    if len(digits) <= 15:
        return digits
    return f"{float(n):.3g}" if len(digits) <= 308 else f"about 1e{len(digits) - 1}"


def check_memory(nbytes: int, what: str) -> None:
    """Refuse, before allocating, working arrays beyond `MEMORY_LIMIT`.

    Parameters
    ----------
    nbytes : int
        The bytes the call would allocate.
    what : str
        What would allocate them, for the message.

    Raises
    ------
    ValueError
        If `nbytes` exceeds `MEMORY_LIMIT`; the message gives both sizes.
    """
    if nbytes > MEMORY_LIMIT:
        raise ValueError(f"{what} would need {_size(nbytes)} of memory, more than "
                         f"MEMORY_LIMIT = {_size(MEMORY_LIMIT)} "
                         f"(balking.model.checks.MEMORY_LIMIT)")


__all__ = ["MEMORY_LIMIT"]
