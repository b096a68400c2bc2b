"""Closed-form analysis of queues with several servers: the M/M/c/K queue, the
finite-source M/M/c//N queue (the machine repairman with c repairmen) and the balking
thresholds of Naor's model with c servers (Knudsen 1972).

Both queues are birth-death chains on the number n in the system, with death rate
min(n, c) mu: their stationary laws are normalised products of the ratios of birth to
death rates, computed in log space so that they stay finite at any load. With c = 1 they
are the M/M/1/K queue of `balking.exact.naor` to the last bit, and Knudsen's thresholds
are Naor's (docs/model.md, section "Several operators: the exact analysis").

References
----------
N. C. Knudsen (1972), "Individual and social optimization in a multiserver queue with a
general cost-benefit structure", Econometrica 40(3):515-528.
D. Gross, J. F. Shortle, J. M. Thompson and C. M. Harris (2008), Fundamentals of
Queueing Theory, 4th ed., sections 2.5 (M/M/c/K) and 2.7 (finite source).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import special

from ..model.checks import check_int, check_memory, check_real, int_text
from .naor import REAL_RANGE, naor_threshold

__all__ = ["MMcK", "mmck", "MachineRepair", "machine_repair", "multiserver_threshold",
           "multiserver_welfare", "multiserver_social_threshold"]


def _rate(name: str, value) -> float:
    """`value` as a float, or ValueError unless it is a real number in `REAL_RANGE`."""
    return check_real(name, value, *REAL_RANGE, what="a finite real number")


def _law(log_weights: np.ndarray) -> np.ndarray:
    """The distribution proportional to exp(`log_weights`), read-only."""
    weights = np.exp(log_weights - log_weights.max())
    pi = weights / weights.sum()
    pi.flags.writeable = False
    return pi


def _log_servers(n: np.ndarray, c: int) -> np.ndarray:
    """log of the product of the death rates' server counts, prod_{i=1}^{n} min(i, c):
    log(min(n, c)!) + max(n - c, 0) log c; exactly 0 when c = 1."""
    return special.gammaln(np.minimum(n, c) + 1.0) + np.maximum(n - c, 0) * math.log(c)


class _Chain:
    """What the two queues share: the mean number in the system, in the queue and in
    service of a law `pi` over 0 .. len(pi) - 1 with `c` servers."""

    lam: float
    mu: float
    c: int
    pi: np.ndarray

    def _settle(self, size: str, low: int, log_births) -> None:
        """Check the fields, and set `pi` over 0 .. the field `size` (>= `low`): log weight
        n log(lam / mu) - log prod_{i <= n} min(i, c) + `log_births(n, size)`, the log of
        the product of the birth rates' factors beyond lam."""
        lam, mu = _rate("lam", self.lam), _rate("mu", self.mu)
        c, top = check_int("c", self.c, 1), check_int(size, getattr(self, size), low)
        check_memory(4 * 8 * (top + 1), f"a law over 0 .. {size} = {int_text(top)}")
        n = np.arange(top + 1)
        log_weights = n * (math.log(lam) - math.log(mu)) - _log_servers(n, c)
        pi = _law(log_weights + log_births(n, top))
        for name, value in (("lam", lam), ("mu", mu), ("c", c), (size, top), ("pi", pi)):
            object.__setattr__(self, name, value)

    @property
    def L(self) -> float:
        """Mean number in the system (a sum, not `np.dot`, whose BLAS kernel rounds as the
        CPU it selects for does)."""
        return float((np.arange(len(self.pi)) * self.pi).sum())

    @property
    def Lq(self) -> float:
        """Mean number waiting, those in service excluded."""
        n = np.arange(len(self.pi))
        return float((np.maximum(n - self.c, 0) * self.pi).sum())

    @property
    def busy(self) -> float:
        """Mean number of busy servers, E[min(n, c)]."""
        n = np.arange(len(self.pi))
        return float((np.minimum(n, self.c) * self.pi).sum())

    @property
    def W(self) -> float:
        """Mean sojourn of an admitted customer, ``L / throughput`` (Little's law); nan
        when nobody is admitted."""
        rate = self.throughput
        return self.L / rate if rate > 0 else math.nan

    @property
    def Wq(self) -> float:
        """Mean wait before service of an admitted customer, ``Lq / throughput``; nan when
        nobody is admitted."""
        rate = self.throughput
        return self.Lq / rate if rate > 0 else math.nan


@dataclass(frozen=True, eq=False)
class MMcK(_Chain):
    """Stationary M/M/c/K queue: arrival rate ``lam``, ``c`` servers of rate ``mu`` each,
    capacity ``K``.

    ``K`` counts the customers in service; an arrival that finds ``K`` present is lost
    (blocked). ``pi[n]`` is the stationary probability of ``n`` in the system,
    proportional to a**n / n! for n <= c and to a**c / c! (a / c)**(n - c) above, with a
    = lam / mu. With ``K < c`` only K servers can be busy (the Erlang loss system
    M/M/K/K).

    Parameters
    ----------
    lam, mu : float
        Arrival rate and the service rate of one server, in `REAL_RANGE`.
    c : int
        Servers, >= 1.
    K : int
        System capacity, >= 0.

    Raises
    ------
    ValueError
        If a rate is outside `REAL_RANGE`, `c` or `K` is not an integer in range, or the
        distribution would need more than `balking.model.checks.MEMORY_LIMIT`.

    See Also
    --------
    mmck : the same, as a function.
    balking.exact.naor.MM1K : c = 1, to which this is equal to the last bit.
    """

    lam: float
    """Arrival rate (> 0)."""
    mu: float
    """Service rate of one server (> 0)."""
    c: int
    """Servers (>= 1)."""
    K: int
    """System capacity, those in service included (>= 0)."""
    pi: np.ndarray = field(init=False, repr=False)
    """Stationary distribution of the number in system, length ``K + 1`` (read-only)."""

    def __post_init__(self):
        self._settle("K", 0, lambda n, K: 0.0)

    @property
    def offered_load(self) -> float:
        """Offered load ``a = lam / mu``, in servers."""
        return self.lam / self.mu

    @property
    def throughput(self) -> float:
        """Rate of admitted customers, ``lam * (1 - pi[K])``."""
        return self.lam * float(self.pi[:-1].sum())

    @property
    def balk_prob(self) -> float:
        """Probability that an arrival finds the system full, ``pi[K]``: the blocking
        probability (Erlang's B formula when ``K == c``)."""
        return float(self.pi[-1])

    @property
    def wait_prob(self) -> float:
        """Probability that an arrival finds every server busy and room to wait:
        ``sum(pi[c:K])``, Erlang's C formula as K grows without bound (lam < c mu)."""
        return float(self.pi[self.c:-1].sum()) if self.K > self.c else 0.0


def mmck(lam: float, mu: float, c: int, K: int) -> MMcK:
    """The stationary M/M/c/K queue.

    Parameters
    ----------
    lam, mu : float
        Arrival rate and the service rate of one server, in `REAL_RANGE`.
    c : int
        Servers, >= 1.
    K : int
        System capacity (those in service included), >= 0.

    Returns
    -------
    MMcK
        The queue: its distribution ``pi`` and ``L``, ``Lq``, ``W``, ``Wq``, ``busy``,
        ``throughput``, ``balk_prob``, ``wait_prob``.

    Raises
    ------
    ValueError
        As `MMcK`.

    Examples
    --------
    >>> q = mmck(1.0, 1.0, 2, 2)  # Erlang B with a = 1, c = 2: 1/5
    >>> q.pi
    array([0.4, 0.4, 0.2])
    >>> round(q.balk_prob, 6), round(q.L, 6), q.Lq
    (0.2, 0.8, 0.0)
    """
    return MMcK(lam, mu, c, K)


@dataclass(frozen=True, eq=False)
class MachineRepair(_Chain):
    """Stationary finite-source M/M/c//N queue: the machine repairman with ``c``
    repairmen.

    Each of ``N`` machines works for an Exp(``lam``) time, then waits for one of ``c``
    repairmen, who repairs it in an Exp(``mu``) time (FIFO). ``pi[n]`` is the stationary
    probability of n machines at the repair facility (waiting or in repair), proportional
    to N! / (N - n)! (lam / mu)**n / prod_{i=1}^{n} min(i, c). With endless tasks, a
    FIFO operator, events that strike each working boat at rate lam / n_boats
    (``event_process = "per-boat"``) and every boat joining, the requests in the system
    are this chain with ``N = n_boats``, lam the per-boat rate.

    Parameters
    ----------
    lam : float
        Breakdown rate of one working machine, in `REAL_RANGE`.
    mu : float
        Repair rate of one repairman, in `REAL_RANGE`.
    c : int
        Repairmen, >= 1.
    N : int
        Machines, >= 1.

    Raises
    ------
    ValueError
        If a rate is outside `REAL_RANGE`, `c` or `N` is not an integer in range, or the
        distribution would need more than `balking.model.checks.MEMORY_LIMIT`.

    See Also
    --------
    machine_repair : the same, as a function.
    """

    lam: float
    """Breakdown rate of one working machine (> 0)."""
    mu: float
    """Repair rate of one repairman (> 0)."""
    c: int
    """Repairmen (>= 1)."""
    N: int
    """Machines (>= 1)."""
    pi: np.ndarray = field(init=False, repr=False)
    """Stationary distribution of the machines at the facility, length ``N + 1``."""

    def __post_init__(self):
        # The births (N - n + 1) lam of the steps to n multiply to N! / (N - n)! lam**n.
        self._settle("N", 1, lambda n, N: special.gammaln(N + 1.0) - special.gammaln(N - n + 1.0))

    @property
    def throughput(self) -> float:
        """Rate of breakdowns (equal to the rate of repairs), ``lam * (N - L)``."""
        return self.lam * (self.N - self.L)

    @property
    def working(self) -> float:
        """Mean number of working machines, ``N - L``."""
        return self.N - self.L


def machine_repair(lam: float, mu: float, c: int, N: int) -> MachineRepair:
    """The stationary machine-repairman queue M/M/c//N.

    Parameters
    ----------
    lam : float
        Breakdown rate of one working machine, in `REAL_RANGE`.
    mu : float
        Repair rate of one repairman, in `REAL_RANGE`.
    c : int
        Repairmen, >= 1.
    N : int
        Machines, >= 1.

    Returns
    -------
    MachineRepair
        The queue: ``pi`` and the mean number at the facility ``L``, waiting ``Lq``, in
        repair ``busy``, its ``throughput``, the mean sojourn ``W`` and wait ``Wq``.

    Raises
    ------
    ValueError
        As `MachineRepair`.

    Examples
    --------
    >>> q = machine_repair(0.05, 0.27, 1, 5)  # the paper's boats, per-boat events
    >>> round(q.W, 3), round(q.throughput, 4)
    (7.092, 0.1846)
    """
    return MachineRepair(lam, mu, c, N)


def multiserver_threshold(R: float, C: float, mu: float, c: int, *,
                          rtol: float = 1e-9) -> int:
    """Knudsen's individual balking capacity with ``c`` servers: floor(c R mu / C), or 0
    when a customer's own service already costs more than its gain (R mu < C).

    A customer who finds n present waits (n - c + 1) / (c mu) when n >= c (the c servers
    free one place at rate c mu) and nothing otherwise, then is served in a mean 1 / mu;
    he joins iff R >= C times that, i.e. iff n < c R mu / C when R mu >= C. The capacity
    counts the customer's own service, as Naor's (join iff fewer than it are present).

    Parameters
    ----------
    R : float
        A customer's gain from service, in `REAL_RANGE`.
    C : float
        A customer's cost per unit of time in the system, in `REAL_RANGE`.
    mu : float
        Service rate of one server, in `REAL_RANGE`.
    c : int
        Servers, >= 1.
    rtol : float, default 1e-9
        Relative tolerance to an integer (as `balking.exact.naor.naor_threshold`), in
        [0, 1).

    Returns
    -------
    int
        The capacity n_e; `balking.exact.naor.naor_threshold` when c = 1.

    Raises
    ------
    ValueError
        If an argument is out of its range.

    Examples
    --------
    >>> multiserver_threshold(1.0, 0.1, 0.3, 1), multiserver_threshold(1.0, 0.1, 0.3, 2)
    (3, 6)
    >>> multiserver_threshold(1.0, 0.5, 0.3, 4)  # R mu / C = 0.6: nobody joins
    0
    """
    c = check_int("c", c, 1)
    alone = naor_threshold(R, C, mu, rtol=rtol)
    return naor_threshold(R, C, c * mu, rtol=rtol) if alone >= 1 else 0


def _welfare_curve(R: float, C: float, lam: float, mu: float, c: int,
                   K_max: int) -> np.ndarray:
    """Welfare lam (1 - pi_K) R - C L(K) of M/M/c/K for K = 0 .. K_max, by log-space
    running sums of the unnormalised law (stable at any load)."""
    n = np.arange(K_max + 1)
    log_weights = n * (math.log(lam) - math.log(mu)) - _log_servers(n, c)
    log_total = np.logaddexp.accumulate(log_weights)
    admitted = np.concatenate(([0.0], np.exp(log_total[:-1] - log_total[1:])))
    with np.errstate(divide="ignore"):
        log_moment = np.logaddexp.accumulate(log_weights + np.log(n))
    mean = np.exp(log_moment - log_total)
    return lam * admitted * R - C * mean


def _capacities(R, C, lam, mu, c, rtol) -> tuple[float, float, float, float, int, float, int]:
    """The checked arguments and the largest capacity searched, n_e + 1."""
    R, C = _rate("R", R), _rate("C", C)
    lam, mu = _rate("lam", lam), _rate("mu", mu)
    c = check_int("c", c, 1)
    rtol = check_real("rtol", rtol, 0.0, 1.0, what="a relative tolerance", open_high=True)
    K_max = multiserver_threshold(R, C, mu, c, rtol=rtol) + 1
    check_memory(6 * 8 * (K_max + 1), f"the welfare up to K = {int_text(K_max)}")
    return R, C, lam, mu, c, rtol, K_max


def multiserver_welfare(R: float, C: float, lam: float, mu: float, c: int, K):
    """The social welfare rate ``lam * (1 - pi_K) * R - C * L(K)`` of M/M/c/K.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival rate and the service rate of one server, in `REAL_RANGE`.
    c : int
        Servers, >= 1.
    K : int
        Capacity, >= 0.

    Returns
    -------
    float
        The welfare rate; `balking.exact.naor.welfare` when c = 1.

    Raises
    ------
    ValueError
        If an argument is out of its range.

    Examples
    --------
    >>> round(multiserver_welfare(10.0, 1.0, 0.9, 1.0, 1, 2), 6)
    5.380074
    """
    q = mmck(lam, mu, c, K)
    return q.throughput * _rate("R", R) - _rate("C", C) * q.L


def multiserver_social_threshold(R: float, C: float, lam: float, mu: float, c: int, *,
                                 rtol: float = 1e-9) -> int:
    """The socially optimal capacity n_o with ``c`` servers: the K >= 0 maximising
    `multiserver_welfare`.

    The search runs over K = 0 .. multiserver_threshold(R, C, mu, c) + 1, which holds
    the optimum since Knudsen proved n_o <= n_e.

    Parameters
    ----------
    R, C : float
        Gain from service and cost per unit of time in the system, in `REAL_RANGE`.
    lam, mu : float
        Arrival rate and the service rate of one server, in `REAL_RANGE`.
    c : int
        Servers, >= 1.
    rtol : float, default 1e-9
        Values within relative `rtol` of the best count as ties, resolved to the smallest
        K; in [0, 1).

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
    >>> [multiserver_social_threshold(10.0, 1.0, 0.9, 1.0, c) for c in (1, 2, 3)]
    [4, 12, 17]
    """
    R, C, lam, mu, c, rtol, K_max = _capacities(R, C, lam, mu, c, rtol)
    values = _welfare_curve(R, C, lam, mu, c, K_max)
    good = values >= values.max() - rtol * np.abs(values).max()
    return int(np.argmax(good))
