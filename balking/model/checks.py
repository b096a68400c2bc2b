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
    """An integer that is not a bool."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def is_real(value) -> bool:
    """A real number (not a bool); NaN is left to the range checks, which refuse it."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ValueError(f"{name} must be {allowed}, got {value!r}")


def _num(x: float) -> str:
    """A bound as written in a message: 1e-9, 1e9, 0, 1, 0.5."""
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e").replace("e+", "e")


def check_real(name: str, value, low: float, high: float, *, what: str = "a number",
                open_low: bool = False, open_high: bool = False, note: str = "") -> float:
    """`value` as a float, or ValueError unless it is a real in the interval (not NaN);
    `note` follows the interval in the message."""
    if not (is_real(value) and (low < value if open_low else low <= value)
            and (value < high if open_high else value <= high)):
        interval = (f"{'(' if open_low else '['}{_num(low)}, {_num(high)}"
                    f"{')' if open_high else ']'}")
        raise ValueError(f"{name} must be {what} in {interval}{note}, got {value!r}")
    return float(value)


def check_int(name: str, value, low: int, high: int | None = None) -> int:
    """`value` as an int, or ValueError unless it is an integer (not a bool) in range."""
    if not ((type(value) is int or is_int(value)) and low <= value
            and (high is None or value <= high)):
        allowed = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ValueError(f"{name} must be an integer {allowed}, got {value!r}")
    return int(value)


def check_choice(name: str, value, choices: Sequence[str]) -> str:
    """`value`, or ValueError unless it is one of the strings `choices`."""
    require(isinstance(value, str) and value in choices, name, f"one of {tuple(choices)}",
             value)
    return value


def as_tuple(name: str, value, allowed: str) -> tuple:
    """A sequence (a list, a tuple, a 1-D array; not a string) as a tuple."""
    ok = (isinstance(value, Sequence) and not isinstance(value, (str, bytes))
          or isinstance(value, np.ndarray) and value.ndim == 1)
    require(ok, name, allowed, value)
    return tuple(value)


def as_floats(name: str, value, allowed: str) -> np.ndarray:
    """`value` as an array of floats, or ValueError naming `name` if it is not numbers."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {allowed}, got {value!r}") from None


_UNITS = ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB")


def _size(nbytes: int) -> str:
    """A memory size in binary units (512 bytes, 1 GiB, 7.28 TiB); beyond, its power of ten."""
    for power, unit in enumerate(_UNITS):
        if nbytes < 1024 ** (power + 1):
            return f"{nbytes / 1024**power:.3g} {unit}"
    return f"{int_text(nbytes)} bytes"


def int_text(n: int) -> str:
    """An integer as written in a message: in full up to 15 digits, then rounded (2.7e+16);
    beyond the floats, its power of ten."""
    digits = str(int(n))
    if len(digits) <= 15:
        return digits
    return f"{float(n):.3g}" if len(digits) <= 308 else f"about 1e{len(digits) - 1}"


def check_memory(nbytes: int, what: str) -> None:
    """ValueError if `nbytes` (what `what` would allocate) exceeds `MEMORY_LIMIT`."""
    if nbytes > MEMORY_LIMIT:
        raise ValueError(f"{what} would need {_size(nbytes)} of memory, more than "
                         f"MEMORY_LIMIT = {_size(MEMORY_LIMIT)} "
                         f"(balking.model.checks.MEMORY_LIMIT)")


__all__ = ["MEMORY_LIMIT"]
