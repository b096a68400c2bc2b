"""Checks for the notebooks' papermill parameters.

papermill injects parameters as plain assignments after a notebook's `parameters` cell,
and a misspelt name is only logged. A notebook therefore ends its parameters cell with
`PARAMETERS = parameter_names(globals())` and calls `check_parameters(globals(),
PARAMETERS)` in the next cell: an injected name that is not a parameter, or a value
whose type differs from the default's, stops the run with a clear error.
"""

from __future__ import annotations

import copy


def _public(namespace: dict) -> dict:
    return {k: v for k, v in namespace.items()
            if not k.startswith("_") and k not in ("In", "Out", "get_ipython", "exit", "quit")
            and not callable(v) and type(v).__name__ != "module"}


def parameter_names(namespace: dict) -> dict:
    """The parameters defined so far and their default values (a snapshot)."""
    return copy.deepcopy(_public(namespace))


def check_parameters(namespace: dict, defaults: dict) -> dict:
    """The current values of the parameters, after checking names and types.

    Raises `ValueError` for a name set after the parameters cell that is not a parameter,
    and `TypeError` for a value of another type than its default (an int is accepted
    for a float).
    """
    unknown = sorted(set(_public(namespace)) - set(defaults) - {"PARAMETERS"})
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; this notebook's parameters are "
                         f"{sorted(k for k in defaults if k != 'PARAMETERS')}")
    values = {}
    for name, default in defaults.items():
        if name == "PARAMETERS":
            continue
        value = namespace[name]
        ok = isinstance(value, type(default)) or (
            isinstance(default, float) and isinstance(value, int)
            and not isinstance(value, bool))
        if isinstance(default, int) and isinstance(value, bool) != isinstance(default, bool):
            ok = False
        if not ok:
            raise TypeError(f"parameter {name} must be of type {type(default).__name__} "
                            f"like its default {default!r}, got {value!r}")
        values[name] = value
    return values
