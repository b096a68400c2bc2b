"""What the environments' agents observe, as Gymnasium spaces: the integer views of
`balking.simulation.external.Stepper` as `MultiDiscrete`, or the same values as a flat
`Box` of float32 (which wrappers that need a Box, such as SuperSuit's, accept).

The Box has one bound for every entry, the largest entry's (the MultiDiscrete's `nvec`
gives each entry's own): SuperSuit's `agent_indicator_v0` writes its indicator as the
largest bound while declaring the smallest, so per-entry bounds would put its
observations out of its own space."""

from __future__ import annotations

import numpy as np
import gymnasium
from gymnasium import spaces

from ..model.checks import check_choice

OBSERVATIONS = ("multidiscrete", "box")
"""The observation types: integers in a `MultiDiscrete`, or the same as a float32 `Box`."""

ACTION_MASK = np.ones(2, np.int8)
ACTION_MASK.setflags(write=False)
"""The deciding boat's action mask: joining and balking are always allowed (read-only,
so that every info may hold this one array)."""

IGNORED_MASK = np.array([1, 0], np.int8)
IGNORED_MASK.setflags(write=False)
"""A boat's action mask in the parallel API when it is not deciding: its action is
ignored, and the mask leaves one action (0) so that a masked sampler still has one."""


def observation_space(nvec, observation: str) -> spaces.Space:
    """The space of a view whose entries take `nvec` values each (0 .. nvec - 1).

    Parameters
    ----------
    nvec : sequence of int
        The number of values of each entry (`Stepper.boat_nvec`, `Stepper.team_nvec`).
    observation : {"multidiscrete", "box"}
        The kind of space (`OBSERVATIONS`).

    Returns
    -------
    gymnasium.spaces.Space
        `MultiDiscrete(nvec)`, or a float32 `Box` of len(nvec) entries in
        [0, max(nvec) - 1].

    Raises
    ------
    ValueError
        If `observation` is not one of `OBSERVATIONS`.
    """
    check_choice("observation", observation, OBSERVATIONS)
    nvec = np.asarray(nvec, np.int64)
    if observation == "multidiscrete":
        return spaces.MultiDiscrete(nvec)
    return spaces.Box(0.0, float(nvec.max() - 1), (len(nvec),), np.float32)


def as_observation(view: np.ndarray, observation: str) -> np.ndarray:
    """A view as an element of `observation_space(..., observation)`.

    Parameters
    ----------
    view : numpy.ndarray
        An int64 view of `Stepper` (`boat_view`, `boat_views`, `team_view`).
    observation : {"multidiscrete", "box"}
        The kind of space (not checked here).

    Returns
    -------
    numpy.ndarray
        `view` itself for "multidiscrete", a float32 copy for "box".
    """
    return view if observation == "multidiscrete" else view.astype(np.float32)


def check_render_mode(render_mode, modes) -> None:
    """Refuse a `render_mode` that is neither None nor one of `modes`.

    Parameters
    ----------
    render_mode : str or None
        The mode asked for.
    modes : sequence of str
        The modes the environment renders in (its `metadata["render_modes"]`).

    Raises
    ------
    ValueError
        If `render_mode` is neither None nor one of `modes`.
    """
    if render_mode not in (None, *modes):
        raise ValueError(f"render_mode must be None or one of {list(modes)}, got "
                         f"{render_mode!r}")


class Boats:
    """What the AEC and parallel environments of the boats share: their spaces as
    PettingZoo's APIs ask for them (read from the `observation_spaces` and
    `action_spaces` dicts an environment fills by agent), and their rendering as text (of
    the episode's `Stepper`, `_episode`, under `render_mode`)."""

    def observation_space(self, agent):
        """A boat's observation space.

        Parameters
        ----------
        agent : str
            The boat, "boat_0" ... "boat_{n-1}".

        Returns
        -------
        gymnasium.spaces.Space
            `MultiDiscrete([n_events + 1, max_tasks + 1, capacity + 1])`, or the same
            values' float32 `Box`.
        """
        return self.observation_spaces[agent]

    def action_space(self, agent):
        """A boat's action space.

        Parameters
        ----------
        agent : str
            The boat, "boat_0" ... "boat_{n-1}".

        Returns
        -------
        gymnasium.spaces.Discrete
            `Discrete(2)`: 0 join, 1 balk.
        """
        return self.action_spaces[agent]

    def render(self):
        """The state as text (and a warning if no `render_mode` was given).

        Returns
        -------
        str or None
            The time, the decisions, each boat's status and tasks left, the operator's
            queue and the team reward; None without a `render_mode`.
        """
        if self.render_mode is None:
            gymnasium.logger.warn("render() was called without a render_mode")
            return None
        return self._episode.text()

    def close(self):
        """Nothing to release: the episode's arrays go with the environment."""
