"""Checks for the notebooks' papermill parameters.

papermill injects parameters as plain assignments in a cell after a notebook's
`parameters` cell, and a misspelt name is only logged. A notebook therefore ends its
parameters cell with `record_defaults(namespace=globals())`, which stores the defaults
(a bare call, so that papermill's parser does not take it for a parameter; the keyword
keeps it from being read as part of the last parameter's line), and starts the next cell
with

    params = check_parameters(globals(), seeds=integer(1), reading=field("reading"), ...)

which stops the run, before anything is computed or written, when an injected name is not
a parameter, a value's type differs from its default's, a value breaks its rule, or the
output folder (`BALKING_OUTPUT`) is a file or cannot be written. Every bad parameter is
named in one `ValueError`, with what it allows. `check` applies rules that depend on
other, already checked, parameters (`check(params, last=integer(1, episodes))`).

Run All again in a live kernel works: the parameters are the names the parameters cell
assigns (read from the cell's source, IPython's `In[-1]`), not whatever else the first
run left in the namespace, and a name counts as injected only if it is new or bound to
another object since `record_defaults`.

A rule is a function `rule(name, value)` that raises `ValueError` naming `name`:
`integer` and `real` (the range checks of `balking.model.checks`), `one_of` (one of some
strings), `field` (a `Scenario` field's own check) and `each` (every item of a list).

The commentary that quotes results is written by code, so that it says what this run
gives: `prose` renders an f-string as Markdown (an output, which nbval compares), with the
numbers formatted by `number`, `pm` (mean +- SEM), `percent` and `interval`, the
comparisons worded by `versus` and `differs`, the readings listed by `readings_text`, and
the run named by `run_parameters`.
"""

from __future__ import annotations

import ast
import copy
import math
import os
import re
import tempfile
import textwrap
from collections.abc import Callable, Iterable

from ..model.checks import check_choice, check_int, check_real, is_int, is_real
from ..model.scenario import Scenario
from ..store.paths import output_root

Rule = Callable[[str, object], None]

_DEFAULTS = "__parameter_defaults__"
"""Where `record_defaults` keeps the defaults in the notebook's namespace."""
_BOUND = "__parameter_bound__"
"""Where `record_defaults` keeps the other names bound then, with their objects' ids (not
the objects: an earlier run's tables are not kept alive)."""


def _public(namespace: dict) -> dict:
    return {k: v for k, v in namespace.items()
            if not k.startswith("_") and k not in ("In", "Out", "get_ipython", "exit", "quit")
            and not callable(v) and type(v).__name__ != "module"}


def _assigned(source: str) -> list[str] | None:
    """The names a cell's top-level assignments bind, in order (None if it does not parse)."""
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return None
    targets = []
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets += node.targets
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets.append(node.target)
    return list(dict.fromkeys(n.id for t in targets for n in ast.walk(t)
                              if isinstance(n, ast.Name)))


def _parameter_names(namespace: dict) -> list[str]:
    """The names of the parameters cell: those its source assigns when IPython's `In[-1]`
    is the cell calling `record_defaults`; else the ones recorded before; else every
    public name (a namespace that is not a kernel's)."""
    cells = namespace.get("In")
    if isinstance(cells, list) and cells and isinstance(cells[-1], str) \
            and "record_defaults" in cells[-1]:
        names = _assigned(cells[-1])
        if names is not None:
            return [n for n in names if n in namespace]
    if _DEFAULTS in namespace:
        return [n for n in namespace[_DEFAULTS] if n in namespace]
    return list(_public(namespace))


def record_defaults(namespace: dict) -> None:
    """Store the parameters and their default values in `namespace`.

    Parameters
    ----------
    namespace : dict
        The notebook's `globals()`, at the end of its parameters cell. The parameters are
        the names that cell assigns (see the module's docstring); the other names bound
        now are noted too, so that `check_parameters` tells the names papermill injects
        from those an earlier Run All left.
    """
    names = _parameter_names(namespace)
    namespace[_DEFAULTS] = copy.deepcopy({n: namespace[n] for n in names})
    namespace[_BOUND] = {n: id(v) for n, v in _public(namespace).items() if n not in names}


def output_problem() -> str | None:
    """Why the output folder cannot take the run's figures and tables, if it cannot.

    Returns
    -------
    str or None
        None if `balking.store.paths.output_root()` (`BALKING_OUTPUT`) is a folder, or a
        path where one can be made, in which a file can be written (tried with a temporary
        file, removed at once; nothing is made); else a message naming BALKING_OUTPUT.
    """
    folder = output_root()
    named = ("BALKING_OUTPUT" if os.environ.get("BALKING_OUTPUT")
             else "BALKING_OUTPUT (not set: the default)")
    existing = folder.absolute()
    while not existing.is_dir() and existing != existing.parent:
        if existing.exists() or existing.is_symlink():
            what = "is" if existing == folder.absolute() else f"lies in {existing}, which is"
            return (f"{named} must be a folder where the figures and tables can be written, "
                    f"got {str(folder)!r}, which {what} not a folder")
        existing = existing.parent
    try:
        fd, probe = tempfile.mkstemp(dir=existing, prefix=".balking-", suffix=".tmp")
    except OSError as error:
        return (f"{named} must be a folder where the figures and tables can be written, "
                f"got {str(folder)!r}: {existing} cannot be written ({error.strerror})")
    os.close(fd)
    os.unlink(probe)
    return None


def _type_error(name: str, default, value) -> str | None:
    """Why `value` cannot replace `default` (an int may replace a float), or None."""
    if isinstance(default, float):
        ok = is_real(value)
    elif isinstance(default, int) and not isinstance(default, bool):
        ok = is_int(value)
    else:
        ok = isinstance(value, type(default))
    if ok:
        return None
    return (f"{name} must be of type {type(default).__name__} like its default "
            f"{default!r}, got {value!r}")


def _failures(params: dict, rules: dict[str, Rule]) -> list[str]:
    problems = []
    for name, rule in rules.items():
        try:
            rule(name, params[name])
        except ValueError as error:
            problems.append(str(error))
    return problems


def _raise(problems: list[str]) -> None:
    if len(problems) == 1:
        raise ValueError(problems[0])
    if problems:
        raise ValueError("\n".join([f"{len(problems)} problems with the parameters:",
                                    *problems]))


def check_parameters(namespace: dict, **rules: Rule) -> dict:
    """The parameters' values after checking their names, types and `rules`.

    Parameters
    ----------
    namespace : dict
        The notebook's `globals()`, after papermill's injected cell; `record_defaults`
        must have been called on it.
    **rules : callable
        A rule per parameter, ``rule(name, value)`` (`integer`, `real`, `one_of`, `field`,
        `each`), applied only to a value of its default's type.

    Returns
    -------
    dict
        Each parameter's value, by name, in the parameters cell's order.

    Raises
    ------
    ValueError
        One error naming every name set after the parameters cell that is not a
        parameter, every parameter whose value has another type than its default (an int
        may replace a float) or breaks its rule, and `BALKING_OUTPUT` if the output folder
        cannot be written (`output_problem`).
    RuntimeError
        If `record_defaults` was not called, or a rule names no parameter: errors of the
        notebook, not of its parameters.

    Examples
    --------
    >>> ns = {"seeds": 20, "mu": 0.5}
    >>> record_defaults(namespace=ns)
    >>> ns["seeds"] = 0  # as papermill injects it
    >>> check_parameters(ns, seeds=integer(1), mu=real(0, open_low=True))
    Traceback (most recent call last):
    ...
    ValueError: seeds must be an integer >= 1, got 0
    """
    if _DEFAULTS not in namespace:
        raise RuntimeError("the parameters cell must end with "
                           "record_defaults(namespace=globals())")
    defaults = namespace[_DEFAULTS]
    not_parameters = sorted(set(rules) - set(defaults))
    if not_parameters:
        raise RuntimeError(f"rules for {not_parameters}, which are not parameters")
    bound = namespace.get(_BOUND, {})
    problems = [problem] if (problem := output_problem()) else []
    unknown = sorted(name for name, value in _public(namespace).items()
                     if name not in defaults and bound.get(name) != id(value))
    if unknown:
        problems.append(f"unknown parameter(s) {unknown}; this notebook's parameters are "
                        f"{sorted(defaults)}")
    values = {name: namespace[name] for name in defaults}
    mistyped = {name: message for name in defaults
                if (message := _type_error(name, defaults[name], values[name]))}
    problems += mistyped.values()
    problems += _failures(values, {n: r for n, r in rules.items() if n not in mistyped})
    _raise(problems)
    return values


def check(params: dict, **rules: Rule) -> None:
    """Apply `rules` to the values of `params`, for rules that depend on other, already
    checked, parameters.

    Parameters
    ----------
    params : dict
        The parameters' values (`check_parameters`).
    **rules : callable
        A rule per parameter of `params`, ``rule(name, value)``.

    Raises
    ------
    ValueError
        One error naming every failure.

    Examples
    --------
    >>> params = {"episodes": 40, "last": 50}
    >>> check(params, last=integer(1, params["episodes"]))
    Traceback (most recent call last):
    ...
    ValueError: last must be an integer in [1, 40], got 50
    """
    _raise(_failures(params, rules))


def integer(low: int, high: int | None = None) -> Rule:
    """The rule of an integer (not a bool) in [low, high].

    Parameters
    ----------
    low : int
        The least value allowed.
    high : int, optional
        The largest value allowed; no upper bound if None.

    Returns
    -------
    callable
        ``rule(name, value)``, raising `ValueError` (`balking.model.checks.check_int`).
    """
    return lambda name, value: check_int(name, value, low, high)


def real(low: float, high: float = math.inf, *, open_low: bool = False,
         open_high: bool = False) -> Rule:
    """The rule of a real number (an int is accepted, NaN is not) in [low, high].

    Parameters
    ----------
    low : float
        The lower bound.
    high : float, default inf
        The upper bound.
    open_low, open_high : bool, default False
        Whether `low`, `high` is excluded.

    Returns
    -------
    callable
        ``rule(name, value)``, raising `ValueError` (`balking.model.checks.check_real`).
    """
    return lambda name, value: check_real(name, value, low, high, open_low=open_low,
                                           open_high=open_high)


def one_of(choices: Iterable[str]) -> Rule:
    """The rule of one of some strings (e.g. the options of a notebook's menu).

    Parameters
    ----------
    choices : iterable of str
        The strings allowed.

    Returns
    -------
    callable
        ``rule(name, value)``, raising `ValueError` (`balking.model.checks.check_choice`).

    Examples
    --------
    >>> one_of(["literal", "rates"])("reading", "exact")
    Traceback (most recent call last):
    ...
    ValueError: reading must be one of ('literal', 'rates'), got 'exact'
    """
    choices = tuple(choices)
    return lambda name, value: check_choice(name, value, choices)


def field(scenario_field: str) -> Rule:
    """The rule of a valid value of a `Scenario` field, by the Scenario's own check.

    Parameters
    ----------
    scenario_field : str
        The field, e.g. "mu" or "reading".

    Returns
    -------
    callable
        ``rule(name, value)``, raising `ValueError` with the Scenario's message under the
        parameter's name (and the field it sets, if the names differ).

    Examples
    --------
    >>> field("mu")("mu_test", -1.0)
    Traceback (most recent call last):
    ...
    ValueError: mu_test must be a finite rate in ..., got -1.0 (it sets Scenario.mu)
    """
    def rule(name, value):
        try:
            Scenario(**{scenario_field: value})
        except (TypeError, ValueError) as error:
            message = str(error)
            if message.startswith(f"{scenario_field} "):
                message = name + message[len(scenario_field):]
            else:
                message = f"{name}: {message}"
            if name.partition("[")[0] != scenario_field:
                message += f" (it sets Scenario.{scenario_field})"
            raise ValueError(message) from None
    return rule


def each(rule: Rule, *, min_len: int = 1, including: Iterable = ()) -> Rule:
    """The rule of a list of distinct items, each passing `rule`.

    Parameters
    ----------
    rule : callable
        The rule of each item, applied as ``rule(f"{name}[{i}]", item)``.
    min_len : int, default 1
        The fewest items allowed.
    including : iterable, default ()
        Values the list must hold.

    Returns
    -------
    callable
        ``rule(name, values)``, raising `ValueError` for too few items, an item that
        breaks `rule`, a repeated item or a missing value of `including`.

    Examples
    --------
    >>> each(integer(0), min_len=2)("seeds", [1])
    Traceback (most recent call last):
    ...
    ValueError: seeds must list at least 2 value(s), got [1]
    """
    including = tuple(including)

    def check_list(name, values):
        if len(values) < min_len:
            raise ValueError(f"{name} must list at least {min_len} value(s), got {values!r}")
        for i, value in enumerate(values):
            rule(f"{name}[{i}]", value)
        if len(set(values)) != len(values):
            raise ValueError(f"{name} must list distinct values, got {values!r}")
        missing = [v for v in including if v not in values]
        if missing:
            raise ValueError(f"{name} must include {missing}, got {values!r}")
    return check_list


# --- prose ---

def number(x: float, digits: int = 1) -> str:
    """`x` with `digits` decimals ("-0.0" written "0.0").

    Parameters
    ----------
    x : float
        The number.
    digits : int, default 1
        Decimals.

    Returns
    -------
    str

    Examples
    --------
    >>> number(3.14159, 2), number(-0.04)
    ('3.14', '0.0')
    """
    text = f"{x:.{digits}f}"
    return text.removeprefix("-") if float(text) == 0 else text


def pm(mean: float, sem: float, digits: int | None = None) -> str:
    """A mean and its standard error.

    Parameters
    ----------
    mean, sem : float
        The mean and its standard error.
    digits : int, optional
        Decimals; by default those that give the SEM two significant digits (one to
        three decimals; one for a SEM of 0 or not finite).

    Returns
    -------
    str

    Examples
    --------
    >>> pm(-131.234, 1.43), pm(0.5123, 0.0123)
    ('-131.2 ± 1.4', '0.512 ± 0.012')
    """
    if digits is None:
        finite = 0 < sem < math.inf
        digits = min(3, max(1, 1 - math.floor(math.log10(sem)))) if finite else 1
    return f"{number(mean, digits)} ± {number(sem, digits)}"


def percent(x: float, digits: int = 1) -> str:
    """A percentage.

    Parameters
    ----------
    x : float
        The percentage (8.6 for 8.6 %).
    digits : int, default 1
        Decimals.

    Returns
    -------
    str

    Examples
    --------
    >>> percent(8.63)
    '8.6 %'
    """
    return f"{number(x, digits)} %"


def interval(low: float, high: float, digits: int = 1) -> str:
    """An interval.

    Parameters
    ----------
    low, high : float
        Its ends.
    digits : int, default 1
        Decimals.

    Returns
    -------
    str

    Examples
    --------
    >>> interval(15.81, 18.64)
    '[15.8, 18.6]'
    """
    return f"[{number(low, digits)}, {number(high, digits)}]"


def versus(a: float, b: float, words: tuple[str, str] = ("above", "below"),
           same: str = "level with", digits: int = 1) -> str:
    """How `a` stands to `b`, in words.

    Parameters
    ----------
    a, b : float
        The two numbers.
    words : tuple of str, default ("above", "below")
        The words for `a` larger, and for `a` smaller.
    same : str, default "level with"
        The words for two numbers equal at `digits` decimals.
    digits : int, default 1
        Decimals of the comparison.

    Returns
    -------
    str

    Examples
    --------
    >>> versus(1.0, 2.0), versus(1.01, 1.04)
    ('below', 'level with')
    """
    if number(a, digits) == number(b, digits):
        return same
    return words[0] if a > b else words[1]


def differs(x: float, words: tuple[str, str] = ("above", "below"), unit: str = "",
            digits: int = 1) -> str:
    """A signed difference as its size and direction.

    Parameters
    ----------
    x : float
        The difference.
    words : tuple of str, default ("above", "below")
        The words for a positive, and a negative, difference.
    unit : str, default ""
        Written after the size.
    digits : int, default 1
        Decimals.

    Returns
    -------
    str
        The size, the unit and the direction; "level with" if `x` rounds to 0.

    Examples
    --------
    >>> differs(-17.3, unit=" %"), differs(0.04)
    ('17.3 % below', 'level with')
    """
    size = number(abs(x), digits)
    if float(size) == 0:
        return "level with"
    return f"{size}{unit} {words[0] if x > 0 else words[1]}"


def readings_text(names) -> str:
    """The reward readings `names` in words.

    Parameters
    ----------
    names : sequence of str
        Names of readings ("literal", "rates").

    Returns
    -------
    str
        "neither reading" if `names` is empty, else "the literal reading" or "the literal
        and rates readings".

    Examples
    --------
    >>> readings_text(["literal", "rates"])
    'the literal and rates readings'
    """
    names = list(names)
    if not names:
        return "neither reading"
    return "the " + " and ".join(names) + " reading" + "s" * (len(names) > 1)


def run_parameters(namespace: dict) -> str:
    """The parameters of this run that differ from their defaults, in words.

    Parameters
    ----------
    namespace : dict
        The notebook's `globals()`, in which `record_defaults` stored the defaults.

    Returns
    -------
    str
        "the default parameters", or "the parameters " and each one changed with its
        default.

    Examples
    --------
    >>> ns = {"seeds": 20}
    >>> record_defaults(namespace=ns)
    >>> ns["seeds"] = 5
    >>> run_parameters(ns)
    'the parameters seeds = 5 (default 20)'
    """
    defaults = namespace[_DEFAULTS]
    changed = [f"{name} = {namespace[name]!r} (default {default!r})"
               for name, default in defaults.items() if not _same(namespace[name], default)]
    return "the parameters " + ", ".join(changed) if changed else "the default parameters"


def _same(value, default) -> bool:
    """Whether a parameter's value is its default: by `==` where that gives one truth value
    (an array's gives many), else by their text."""
    try:
        return bool(value == default)
    except (TypeError, ValueError):
        return repr(value) == repr(default)


_LINE_BREAK = re.compile(r"[ \t]*\n(?![ \t]*(?:\n|- ))[ \t]*")
"""A line break inside a paragraph: not before a blank line or a list item."""


def prose(text: str):
    """`text` as Markdown: the output of a code cell that words its results.

    Parameters
    ----------
    text : str
        Markdown, typically an f-string; dedented, and each paragraph and list item
        joined on one line.

    Returns
    -------
    IPython.display.Markdown

    Examples
    --------
    >>> print(prose('''
    ...     A line
    ...     and more.
    ...
    ...     - an item
    ... ''').data)
    A line and more.
    <BLANKLINE>
    - an item
    """
    from IPython.display import Markdown

    return Markdown(_LINE_BREAK.sub(" ", textwrap.dedent(text).strip()))
