"""Tests of the compiled model's state decision by decision, through the step-by-step entry
points (`balking.simulation.external.Stepper`, on `balking.model.kernel.reset` and `step`):
the boats' statuses against their requests, and the event clock against the episode's
noisy lam. Episode totals (the invariant tests of test_runners.py) see neither."""

from dataclasses import replace

import numpy as np
import pytest

from balking import Scenario
from balking.model import kernel
from balking.simulation.external import Stepper

SCENARIO = Scenario(n_boats=3, n_locations=6, episode_events=40, task_time=8.0,
                    event_process="any-boat")
"""Events strike any boat with tasks left, waiting or failed ones too: a failed boat can
join a request of its own while its repair is queued."""


def expected_status(boats: np.ndarray) -> np.ndarray:
    """Each boat's status as its requests in the system make it: failed while a repair of
    its own is queued or in service, else waiting while a request is, else in autonomy."""
    return np.where(boats[:, kernel.REPAIRS] > 0, kernel.FAILED,
                    np.where(boats[:, kernel.PENDING] > 0, kernel.WAITING, kernel.AUTONOMY))


def episodes(stepper: Stepper, seeds, rng):
    """Each decision of every episode of `seeds` (actions drawn at random from `rng`): the
    stepper after `start` and after each action, with the action that led there."""
    for seed in seeds:
        more = stepper.start(seed)
        yield None
        while more:
            action = int(rng.random() < 0.5)
            _, more, _ = stepper.decide(action)
            yield action


def test_each_boats_status_follows_its_requests_after_every_decision():
    """After every decision (and so after every service that came before it), each boat's
    status is the one its pending requests give it; a repaired boat whose join is still
    pending returns to waiting, which happens here many times."""
    stepper = Stepper(SCENARIO, streams="test")
    rng = np.random.default_rng(7)
    previous, repaired_but_waiting = None, 0
    for _ in episodes(stepper, range(20), rng):
        boats = stepper.sim.boats
        np.testing.assert_array_equal(boats[:, kernel.STATUS], expected_status(boats))
        if previous is not None:
            repaired_but_waiting += int(np.sum((previous == kernel.FAILED)
                                               & (boats[:, kernel.STATUS] == kernel.WAITING)))
        previous = boats[:, kernel.STATUS].copy()
    assert repaired_but_waiting >= 20


@pytest.mark.parametrize("noise", [0.5, 0.9])
def test_every_event_gap_is_drawn_at_the_episodes_noisy_lam(noise):
    """Under "any-boat" the event clock runs at rate 1 while events come, so the time from
    one decision to the next is the next unit exponential of the draws divided by the
    episode's lam (the scenario's times its noise factor), the first gap and every later
    one, exactly up to rounding."""
    stepper = Stepper(SCENARIO, streams="test", noise=noise)
    checked, factors = 0, set()
    for seed in range(5):
        more = stepper.start(seed)
        lam = SCENARIO.lam * stepper.factors[0]
        factors.add(stepper.factors[0])
        f, t = stepper.sim.floats, 0.0
        while more:
            row = stepper.sim.ints[kernel.I_ROW]
            gap = stepper.sim.draws[row, kernel.GAP] / lam
            assert f[kernel.F_T] - t == pytest.approx(gap, rel=1e-9, abs=1e-12)
            t = f[kernel.F_T]
            checked += 1
            _, more, _ = stepper.decide(kernel.JOIN)
    assert checked >= 5 * 20 and all(abs(x - 1.0) > 1e-3 for x in factors)


def test_the_draws_of_a_new_page_are_at_the_episodes_noisy_lam_too():
    """Beyond the first page of draws the gaps come from the overflow stream, and are
    still at the episode's lam."""
    s = replace(SCENARIO, episode_events=kernel.PAGE + 30, n_boats=5, n_locations=600,
                task_time=1e6)
    stepper = Stepper(s, streams="test", noise=0.8)
    more = stepper.start(3)
    lam, f, t, checked = s.lam * stepper.factors[0], stepper.sim.floats, 0.0, 0
    while more:
        row = stepper.sim.ints[kernel.I_ROW]
        assert f[kernel.F_T] - t == pytest.approx(stepper.sim.draws[row, kernel.GAP] / lam,
                                                  rel=1e-9, abs=1e-12)
        t, checked = f[kernel.F_T], checked + 1
        _, more, _ = stepper.decide(1)
    assert checked == s.episode_events
