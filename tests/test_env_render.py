"""The environments' pictures (`render_mode="rgb_array"`): what they show is the state, read
by its colours, at every step of episodes of each environment."""

import gymnasium
import numpy as np
import pytest
from scipy import ndimage

from balking import Scenario
from balking.model import kernel
from balking.env import IDS, DecidingBoatEnv, TeamEnv, parallel_env, raw_env
from balking.env.render import COLOURS, RENDER_FPS, RENDER_MODES, Scene, frame

SCENARIOS = [Scenario(), Scenario(n_boats=3, n_locations=7, event_process="any-boat",
                                  discipline="sjf"), Scenario(n_operators=2)]


def regions(picture, colour) -> int:
    """The number of connected regions of `picture` in `colour`, what they enclose (the
    text, a bar) counted with them."""
    return ndimage.label(ndimage.binary_fill_holes(np.all(picture == colour, axis=-1)))[1]


def test_a_scene_is_drawn_by_its_colours():
    """Boat 0 working and deciding, 1 and 3 waiting, 2 failed, 4 done; boat 1's request and
    boat 2's repair queued, boat 3's request in service."""
    scene = Scene(status=np.array([0, 1, 2, 1, 0]), tasks=np.array([6, 4, 5, 3, 0]),
                  max_tasks=6, boat=0, event=1, queue=((1, 1), (2, 2)), served=((3, 1),),
                  decision=7, episode_events=20)
    picture = frame(scene)
    assert picture.dtype == np.uint8 and picture.ndim == 3 and picture.shape[2] == 3
    assert regions(picture, COLOURS["A"]) == 1          # boat 0
    assert regions(picture, COLOURS["W"]) == 4          # boats 1, 3, 1's request, 3's
    assert regions(picture, COLOURS["F"]) == 2          # boat 2 and its repair
    assert regions(picture, COLOURS["D"]) == 1          # boat 4
    assert regions(picture, COLOURS["deciding"]) == 1   # boat 0's frame
    assert regions(picture, COLOURS["slot"]) == 3       # the queue's empty places
    idle = frame(scene._replace(served=(None,), queue=()))
    assert regions(idle, COLOURS["W"]) == 2 and regions(idle, COLOURS["slot"]) == 5
    assert regions(idle, COLOURS["operator"]) == 2      # its frame + the progress bar


def statuses(view, n):
    """Each boat's (status, tasks left) from the team's integer view."""
    return view[2:2 + 2 * n:2], view[3:3 + 2 * n:2]


@pytest.mark.parametrize("s", SCENARIOS, ids=["paper", "three-boats", "two-operators"])
def test_the_team_env_pictures_show_each_boat_status_and_the_requests(s):
    team = TeamEnv(s, render_mode="rgb_array", observation="multidiscrete")
    rng = np.random.default_rng(0)
    checked = 0
    for episode in range(3):
        view, _ = team.reset(seed=3 if episode == 0 else None)
        done = False
        while not done:
            status, tasks = statuses(view, s.n_boats)
            picture = team.render()
            working = (status == 0) & (tasks > 0)
            # every boat box, and every request (queued or served) in its kind's colour
            ints = team._episode.sim.ints  # the requests queued and in service
            requests = int(ints[kernel.I_QUEUED]) + int(ints[kernel.I_BUSY])
            assert regions(picture, COLOURS["A"]) == working.sum()
            boxes = (regions(picture, COLOURS["W"]) + regions(picture, COLOURS["F"]))
            assert boxes == ((status > 0) & (tasks > 0)).sum() + requests
            assert regions(picture, COLOURS["D"]) == (tasks == 0).sum()
            assert regions(picture, COLOURS["deciding"]) == 1
            # one box per operator (and the progress bar once a decision is made)
            bar = team._episode.decision > 0
            assert regions(picture, COLOURS["operator"]) == s.n_operators + bar
            view, _, done, _, _ = team.step(int(rng.random() < 0.5))
            checked += 1
    assert checked > 30


@pytest.mark.parametrize("make", [TeamEnv, DecidingBoatEnv, raw_env, parallel_env])
def test_every_env_renders_in_every_mode(make, capsys):
    for mode in RENDER_MODES:
        e = make(Scenario(), render_mode=mode)
        assert e.metadata["render_modes"] == list(RENDER_MODES)
        assert e.metadata["render_fps"] == RENDER_FPS and e.n_operators == 1
        assert make(Scenario(n_operators=3)).n_operators == 3
        e.reset(seed=0)
        shown = e.render()
        if mode == "rgb_array":
            assert shown.dtype == np.uint8 and shown.shape[2] == 3
        elif mode == "ansi":
            assert "decision 0 of 20" in shown
        else:  # printed, as Gymnasium's human mode shows and returns nothing
            assert shown is None and "decision 0 of 20" in capsys.readouterr().out
        if isinstance(e, parallel_env):
            e.step({e.agents[e._episode.boat]: 0})
        else:
            e.step(0)
        printed = capsys.readouterr().out
        assert ("decision 1 of 20" in printed) == (mode == "human")


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_made_envs_render_pictures(env_id):
    made = gymnasium.make(env_id, render_mode="rgb_array")
    made.reset(seed=0)
    assert made.render().shape[2] == 3
    assert made.metadata["render_fps"] == RENDER_FPS
