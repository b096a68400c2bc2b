"""Closed-form analysis of Naor's observable M/M/1 balking queue.

Customers arrive as a Poisson stream of rate ``lam``, see the number ``n`` in the
system, and join or balk; service is exponential of rate ``mu``. Each customer gains
``R`` from service and pays ``C`` per unit of time in the system. Because every
threshold policy turns the queue into an M/M/1/K chain, the individual, social and
revenue-maximising policies all reduce to a choice of K (docs/model.md, section "Naor's
queue and the exact optimum").

Inputs are checked: R, C, lam and mu must lie in `REAL_RANGE`, capacities be integers
>= 0, and a distribution or a search that would need more memory than
`balking.model.checks.MEMORY_LIMIT` is refused before anything is allocated.

References
----------
P. Naor (1969), "The regulation of queue size by levying tolls",
Econometrica 37(1):15-24.
M. M. Raeissi and A. Farinelli, "Cooperative Queuing Policies for Effective
Human-Multi-Robot Interaction", section "Balking Queue Model", eq. (B-Thresh).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from ..model.checks import check_int, check_memory, check_real, int_text

__all__ = [
    "REAL_RANGE",
    "MM1K",
    "mm1k",
    "naor_threshold",
    "social_threshold",
    "revenue_threshold",
    "welfare",
    "revenue",
]


REAL_RANGE = (1e-100, 1e100)
"""Range of the rates lam and mu, the gain R and the cost rate C. The largest quantity
formed, R mu / C, is then at most 1e300, and every other (rho, C / mu, lam R, a toll) is
finite too."""

_FLOAT = 8
"""Bytes of a float64."""


def _check_positive(name: str, value) -> float:
    """`value` as a float, or ValueError unless it is a real number in `REAL_RANGE`."""
    return check_real(name, value, *REAL_RANGE, what="a finite real number")


def _check_rtol(value) -> float:
    """A relative tolerance in [0, 1): 1 or more would make every value a tie."""
    return check_real("rtol", value, 0.0, 1.0, what="a relative tolerance", open_high=True)


def _check_capacities(name: str, value) -> np.ndarray:
    """Return ``value`` as an int64 array, or raise ValueError unless all are integers >= 0."""
    if isinstance(value, numbers.Integral):
        return np.asarray(check_int(name, value, 0), dtype=np.int64)
    array = np.asarray(value)
    if array.size and (array.dtype.kind not in "iu" or array.min() < 0
                       or array.max() > np.iinfo(np.int64).max):
        raise ValueError(f"{name} must be integers >= 0, got {value!r}")
    return array.astype(np.int64)


def _check_states(what: str, K: int, arrays: int) -> None:
    """Refuse, before allocating, `arrays` working arrays of K + 1 floats beyond the limit."""
    check_memory(arrays * _FLOAT * (K + 1), f"{what} ({arrays} arrays of K + 1 floats)")


@dataclass(frozen=True, eq=False)
class MM1K:
    """Stationary M/M/1/K queue: arrival rate ``lam``, service rate ``mu``, capacity ``K``.

    ``K`` counts the customer in service; an arrival that finds ``K`` present is
    lost. ``pi[n]`` is the stationary probability of ``n`` in the system. It is
    computed as normalised powers of ``rho = lam / mu`` in log space, so it stays
    finite for any ``rho`` and is exactly uniform when ``lam == mu``.

    Parameters
    ----------
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    K : int
        System capacity, >= 0.

    Raises
    ------
    ValueError
        If a rate is outside `REAL_RANGE`, `K` is not an integer >= 0, or the distribution
        would need more than `balking.model.checks.MEMORY_LIMIT`.

    See Also
    --------
    mm1k : the same, as a function.
    """

    lam: float
    """Arrival rate (> 0)."""
    mu: float
    """Service rate (> 0)."""
    K: int
    """System capacity, the one in service included (>= 0)."""
    pi: np.ndarray = field(init=False, repr=False)
    """Stationary distribution of the number in system, length ``K + 1`` (read-only)."""

    def __post_init__(self):
        lam = _check_positive("lam", self.lam)
        mu = _check_positive("mu", self.mu)
        K = check_int("K", self.K, 0)
        _check_states(f"K = {int_text(K)}", K, 4)
        log_weights = np.arange(K + 1) * (math.log(lam) - math.log(mu))
        weights = np.exp(log_weights - log_weights.max())
        pi = weights / weights.sum()
        pi.flags.writeable = False
        object.__setattr__(self, "lam", lam)
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "pi", pi)

    @property
    def rho(self) -> float:
        """Offered load ``lam / mu``."""
        return self.lam / self.mu

    @property
    def L(self) -> float:
        """Mean number in the system (a sum, not `np.dot`, whose BLAS kernel rounds as the
        CPU it selects for does)."""
        return float((np.arange(self.K + 1) * self.pi).sum())

    @property
    def Lq(self) -> float:
        """Mean number waiting, the one in service excluded."""
        return self.L - float(self.pi[1:].sum())

    @property
    def throughput(self) -> float:
        """Rate of admitted customers, ``lam * (1 - pi[K])``."""
        return self.lam * float(self.pi[:-1].sum())

    @property
    def W(self) -> float:
        """Mean sojourn of an admitted customer, ``L / throughput``; nan when ``K == 0``."""
        return self.L / self.throughput if self.K > 0 else math.nan

    @property
    def Wq(self) -> float:
        """Mean wait before service of an admitted customer; nan when ``K == 0``."""
        return self.Lq / self.throughput if self.K > 0 else math.nan

    @property
    def balk_prob(self) -> float:
        """Probability that an arrival finds the system full, ``pi[K]``."""
        return float(self.pi[-1])


def mm1k(lam: float, mu: float, K: int) -> MM1K:
    """The stationary M/M/1/K queue with arrival rate ``lam`` and service rate ``mu``.

    Parameters
    ----------
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    K : int
        System capacity (the one in service included), >= 0.

    Returns
    -------
    MM1K
        The queue: its distribution ``pi`` and ``L``, ``Lq``, ``W``, ``Wq``,
        ``throughput``, ``balk_prob``.

    Raises
    ------
    ValueError
        As `MM1K`.

    Examples
    --------
    >>> q = mm1k(1.0, 2.0, 2)
    >>> q.pi
    array([0.57142857, 0.28571429, 0.14285714])
    >>> round(q.L, 6), round(q.balk_prob, 6)
    (0.571429, 0.142857)
    """
    return MM1K(lam, mu, K)


def naor_threshold(R: float, C: float, mu: float, *, rtol: float = 1e-9) -> int:
    """Individual balking threshold ``floor(R * mu / C)``, as the paper writes it.

    ``R * mu / C`` within relative ``rtol`` of an integer is taken as that integer,
    so that float round-off (``1 * 0.3 / 0.1 == 2.9999999999999996``) does not
    lose one.

    Parameters
    ----------
    R : float
        A customer's gain from service, in `REAL_RANGE`.
    C : float
        A customer's cost per unit of time in the system, in `REAL_RANGE`.
    mu : float
        Service rate, in `REAL_RANGE`.
    rtol : float, default 1e-9
        Relative tolerance to an integer, in [0, 1).

    Returns
    -------
    int
        The threshold n_s.

    Raises
    ------
    ValueError
        If an argument is out of its range.

    Notes
    -----
    Under the paper's eq. (B-Thresh) a customer who finds ``n`` others joins iff
    ``n <= threshold`` (capacity ``threshold + 1``); in Naor's convention, which counts
    the customer's own service, iff ``n < threshold`` (capacity ``threshold``). The
    caller chooses the comparison; :func:`social_threshold` and
    :func:`revenue_threshold` return capacities in Naor's convention. The paper's
    prose ("waiting in the queue") would give a third reading, excluding the one in
    service.

    Examples
    --------
    >>> naor_threshold(1.0, 0.1, 0.3)
    3
    """
    R = _check_positive("R", R)
    C = _check_positive("C", C)
    mu = _check_positive("mu", mu)
    rtol = _check_rtol(rtol)
    ratio = R * mu / C
    nearest = round(ratio)
    if math.isclose(ratio, nearest, rel_tol=rtol, abs_tol=0.0):
        return int(nearest)
    return math.floor(ratio)


def _admitted_and_mean(lam: float, mu: float, K_max: int) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(1 - pi_K, L)`` of M/M/1/K for every K = 0..K_max.

    Uses cumulative sums of positive terms only: powers of ``rho`` when
    ``rho <= 1``, of ``1 / rho`` counted down from the full state otherwise.
    """
    rho = lam / mu
    m = np.arange(K_max + 1, dtype=float)
    if rho <= 1.0:
        weights = rho**m
        total = np.cumsum(weights)
        admitted = np.concatenate(([0.0], total[:-1])) / total
        mean = np.cumsum(m * weights) / total
    else:
        weights = (1.0 / rho) ** m
        total = np.cumsum(weights)
        admitted = np.concatenate(([0.0], np.cumsum(weights[1:]))) / total
        mean = m - np.cumsum(m * weights) / total
    return admitted, mean


def _welfare_curve(R: float, C: float, lam: float, mu: float, K_max: int) -> np.ndarray:
    """Welfare for K = 0..K_max."""
    admitted, mean = _admitted_and_mean(lam, mu, K_max)
    return lam * admitted * R - C * mean


def _revenue_curve(R: float, C: float, lam: float, mu: float, K_max: int) -> np.ndarray:
    """Revenue for K = 0..K_max."""
    admitted, _ = _admitted_and_mean(lam, mu, K_max)
    return lam * admitted * (R - np.arange(K_max + 1) * C / mu)


def _on_curve(curve, R, C, lam, mu, K):
    """Evaluate ``curve`` at the capacities ``K`` (an int or an array of ints)."""
    R, C = _check_positive("R", R), _check_positive("C", C)
    lam, mu = _check_positive("lam", lam), _check_positive("mu", mu)
    ks = _check_capacities("K", K)
    K_max = int(ks.max()) if ks.size else 0
    _check_states(f"K up to {int_text(K_max)}", K_max, _CURVE_ARRAYS)
    values = curve(R, C, lam, mu, K_max)[ks]
    return float(values) if values.ndim == 0 else values


def welfare(R: float, C: float, lam: float, mu: float, K):
    """Naor's social welfare rate ``lam * (1 - pi_K) * R - C * L(K)`` of M/M/1/K.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    K : int or array_like of int
        Capacities, >= 0.

    Returns
    -------
    float or numpy.ndarray
        The welfare rate at `K`: a float for an int, an array for an array.

    Raises
    ------
    ValueError
        If an argument is out of its range, or the capacities need more than
        `balking.model.checks.MEMORY_LIMIT`.

    Examples
    --------
    >>> welfare(10.0, 1.0, 0.9, 1.0, [0, 1, 2])
    array([0.        , 4.26315789, 5.3800738 ])
    """
    return _on_curve(_welfare_curve, R, C, lam, mu, K)


def revenue(R: float, C: float, lam: float, mu: float, K):
    """Toll revenue rate ``lam * (1 - pi_K) * (R - K * C / mu)`` of M/M/1/K.

    The toll ``R - K * C / mu`` leaves indifferent the customer who finds
    ``K - 1`` present (his own service counted, as in Naor), so exactly the
    customers who find fewer than ``K`` present join.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    K : int or array_like of int
        Capacities, >= 0.

    Returns
    -------
    float or numpy.ndarray
        The revenue rate at `K`: a float for an int, an array for an array.

    Raises
    ------
    ValueError
        As `welfare`.
    """
    return _on_curve(_revenue_curve, R, C, lam, mu, K)


_CURVE_ARRAYS = 10
"""Working arrays of K_max + 1 floats that a welfare or revenue curve allocates."""


def _search(R, C, lam, mu, rtol) -> tuple[float, float, float, float, float, int]:
    """The checked R, C, lam, mu, rtol and the largest capacity searched,
    naor_threshold(R, C, mu) + 1."""
    R, C = _check_positive("R", R), _check_positive("C", C)
    lam, mu = _check_positive("lam", lam), _check_positive("mu", mu)
    rtol = _check_rtol(rtol)
    K_max = naor_threshold(R, C, mu) + 1
    _check_states(f"R * mu / C = {R * mu / C:.3g}, searched up to K = {int_text(K_max)},",
                  K_max, _CURVE_ARRAYS)
    return R, C, lam, mu, rtol, K_max


def _first_argmax(values: np.ndarray, rtol: float) -> int:
    """Smallest index whose value is within ``rtol * max|values|`` of the maximum."""
    best = values.max()
    slack = rtol * np.abs(values).max()
    return int(np.flatnonzero(values >= best - slack)[0])


def social_threshold(R: float, C: float, lam: float, mu: float, *, rtol: float = 1e-9) -> int:
    """Naor's socially optimal capacity ``n_o``: the K >= 0 maximising :func:`welfare`.

    Customers join iff fewer than K are present. The search runs over
    K = 0..naor_threshold(R, C, mu) + 1, which holds the optimum since Naor proved
    ``n_o <= n_s``; cost is O(R mu / C) time and memory.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    rtol : float, default 1e-9
        Values within relative `rtol` of the best count as ties, resolved to the
        smallest K; in [0, 1).

    Returns
    -------
    int
        The capacity n_o.

    Raises
    ------
    ValueError
        If an argument is out of its range, or the search needs more than
        `balking.model.checks.MEMORY_LIMIT`.

    Examples
    --------
    >>> social_threshold(10.0, 1.0, 0.9, 1.0), naor_threshold(10.0, 1.0, 1.0)
    (4, 10)
    """
    R, C, lam, mu, rtol, K_max = _search(R, C, lam, mu, rtol)
    return _first_argmax(_welfare_curve(R, C, lam, mu, K_max), rtol)


def revenue_threshold(R: float, C: float, lam: float, mu: float, *, rtol: float = 1e-9) -> int:
    """Naor's revenue-maximising capacity ``n_r``: the K >= 0 maximising :func:`revenue`.

    Customers join iff fewer than K are present, the toll being ``R - K * C / mu``.
    The search runs over K = 0..naor_threshold(R, C, mu) + 1 (a toll for larger K
    is negative). K = 0, the agency admitting nobody, has revenue 0 and is chosen
    only when no K >= 1 earns more, i.e. when ``R * mu / C <= 1``.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival and service rates, in `REAL_RANGE`.
    rtol : float, default 1e-9
        Values within relative `rtol` of the best count as ties, resolved to the
        smallest K; in [0, 1).

    Returns
    -------
    int
        The capacity n_r.

    Raises
    ------
    ValueError
        As `social_threshold`.

    Examples
    --------
    >>> revenue_threshold(10.0, 1.0, 0.9, 1.0)
    2
    """
    R, C, lam, mu, rtol, K_max = _search(R, C, lam, mu, rtol)
    return _first_argmax(_revenue_curve(R, C, lam, mu, K_max), rtol)
