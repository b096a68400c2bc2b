"""Names kept for one release after they moved or were renamed: reading one warns.

A module that renamed or retired a public name keeps it readable for one release with
``__getattr__ = deprecated(__name__, {"OLD": ("what to use instead", getter)})``: reading
``module.OLD`` (or importing it) raises a `DeprecationWarning` naming the replacement and
returns ``getter()``.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping


def deprecated(module: str, names: Mapping[str, tuple[str, Callable[[], object]]]
               ) -> Callable[[str], object]:
    """A module's ``__getattr__`` that serves `names` with a deprecation warning.

    Parameters
    ----------
    module : str
        The module's ``__name__``, for the messages.
    names : mapping of str to (str, callable)
        By old name: what replaces it (said in the warning) and a callable of no argument
        returning the value to give.

    Returns
    -------
    callable
        ``__getattr__(name)``: the value of a deprecated name, after a
        `DeprecationWarning`; an `AttributeError` for any other name.

    Examples
    --------
    >>> import warnings
    >>> getter = deprecated("m", {"OLD": ("m.new()", lambda: 1)})
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     value = getter("OLD")
    >>> value, str(caught[0].message)
    (1, 'm.OLD is deprecated and will be removed in the next release; use m.new()')
    """
    names = dict(names)

    def __getattr__(name: str):
        if name not in names:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        instead, value = names[name]
        warnings.warn(f"{module}.{name} is deprecated and will be removed in the next "
                      f"release; use {instead}", DeprecationWarning, stacklevel=2)
        return value()

    return __getattr__


__all__ = ["deprecated"]
