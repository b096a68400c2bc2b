"""An outside simulator as referee: Ciw simulates the queue-only problem (Poisson arrivals,
exponential services, c servers, balking at a threshold of the number in the system
through Ciw's baulking functions) and its mean sojourn, throughput and balking share are
compared with this package's simulator with c operators and with the M/M/c/K closed
forms (balking.exact.multiserver).

The package's queue-only problem is that queue when no balk fails (p_fail = 0), events
come at rate lam whatever the boats do ("autonomy") and there are more boats than the
threshold lets into the system (some boat always works): a boat joins iff N_q, the
requests in the system, is at most the threshold T, so the capacity is K = T + 1.

Tolerances are statistical, not chosen: each run is R independent replications (fixed
seeds), each replication's statistic a ratio over its own run; two estimates agree when
|z| < 4 for z = (difference) / sqrt(sum of their squared standard errors), the standard
errors from the spread across replications. Every run starts empty and is finite, so
each statistic has a start-up bias of order (relaxation time) / (run length) (a few
time units over about 8 000); the package's throughput divides by the mission time,
which includes the final drain (about W over 8 000). Both are below a tenth of a
standard error here.
"""

import math

import numpy as np
import pytest

from balking import Scenario, ThresholdPolicy, evaluate
from balking.exact.multiserver import mmck

ciw = pytest.importorskip("ciw")

LAM, MU = 0.25, 0.27
"""The paper's event and service rates."""
THRESHOLD = 2
"""Join iff the number in the system is at most 2: capacity 3."""
ARRIVALS = 2000
"""Expected arrivals per replication: a run of ARRIVALS / LAM = 8 000 time units."""
REPLICATIONS = 40
Z_LIMIT = 4.0


def ciw_runs(c: int, seeds) -> np.ndarray:
    """Per replication: (mean sojourn of the admitted, throughput, balking share) of Ciw's
    M/M/c queue balking above THRESHOLD, over the customers arriving in [0, H); the run
    goes on past H until they have all left."""
    horizon = ARRIVALS / LAM
    network = ciw.create_network(
        arrival_distributions=[ciw.dists.Exponential(rate=LAM)],
        service_distributions=[ciw.dists.Exponential(rate=MU)],
        number_of_servers=[c],
        baulking_functions=[lambda n, **_: 1.0 if n > THRESHOLD else 0.0])
    out = []
    for seed in seeds:
        ciw.seed(seed)  # Ciw's own (global) streams
        sim = ciw.Simulation(network)
        sim.simulate_until_max_time(horizon + 400.0)
        records = [r for r in sim.get_all_records() if r.arrival_date < horizon]
        served = [r.exit_date - r.arrival_date for r in records if r.record_type == "service"]
        balked = sum(r.record_type == "baulk" for r in records)
        assert all(r.exit_date < horizon + 400.0 for r in records)
        out.append((np.mean(served), len(served) / horizon, balked / len(records)))
    return np.array(out)


def package_runs(c: int, seeds) -> np.ndarray:
    """The same three statistics of this package's simulator with `c` operators, one
    episode of ARRIVALS decisions per seed."""
    scenario = Scenario(lam=LAM, mu=MU, task_time=math.inf, p_fail=(0.0, 0.0, 0.0),
                        episode_events=ARRIVALS, n_operators=c)
    frame = evaluate(scenario, ThresholdPolicy((THRESHOLD,) * 3), episodes=1, seeds=seeds)
    assert (frame["failures"] == 0).all() and (frame["max_in_system"] <= THRESHOLD + 1).all()
    return np.column_stack([frame["idle_time"] / frame["joins"],
                            frame["joins"] / frame["mission_time"],
                            frame["balks"] / frame["decisions"]])


def theory(c: int) -> np.ndarray:
    q = mmck(LAM, MU, c, THRESHOLD + 1)
    return np.array([q.W, q.throughput, q.balk_prob])


def z_scores(a: np.ndarray, b) -> np.ndarray:
    """z of the difference of the means of replications `a` and `b` (or of `a` and
    exact values `b`)."""
    se2 = a.var(axis=0, ddof=1) / len(a)
    if isinstance(b, np.ndarray) and b.ndim == 2:
        se2 = se2 + b.var(axis=0, ddof=1) / len(b)
        b = b.mean(axis=0)
    return (a.mean(axis=0) - b) / np.sqrt(se2)


@pytest.mark.slow
@pytest.mark.parametrize("c", [1, 2, 3])
def test_ciw_meets_the_mmck_closed_forms(c):
    runs = ciw_runs(c, range(REPLICATIONS))
    z = z_scores(runs, theory(c))
    assert (np.abs(z) < Z_LIMIT).all(), (z, runs.mean(axis=0), theory(c))


@pytest.mark.slow
@pytest.mark.parametrize("c", [1, 2, 3])
def test_ciw_and_the_package_agree(c):
    seeds = range(REPLICATIONS)
    ours, theirs = package_runs(c, seeds), ciw_runs(c, seeds)
    z = z_scores(ours, theirs)
    assert (np.abs(z) < Z_LIMIT).all(), (z, ours.mean(axis=0), theirs.mean(axis=0))
    assert (np.abs(z_scores(ours, theory(c))) < Z_LIMIT).all()
