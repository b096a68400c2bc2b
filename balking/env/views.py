"""What the environments' agents observe, as Gymnasium spaces: the integer views of
`balking.simulation.external.Stepper` in one of three forms (`OBSERVATIONS`).

- "unit" (the default): a float32 `Box` in [0, 1], each entry divided by its own largest
  value (entry k of a view whose entries take nvec[k] values: value / (nvec[k] - 1)).
  Every entry has its own range mapped to the same bounds, so that the wrappers that
  read a Box's bounds take it as it comes: SuperSuit's flatten, dtype, normalize_obs
  (bounds that are each entry's own), pad_observations, agent_indicator (which writes
  its indicator as the largest bound while declaring the smallest: here both are 1) and
  frame_stack; and a neural network meets inputs of one scale.
- "multidiscrete": the integers in a `MultiDiscrete(nvec)`, as a tabular learner indexes
  them.
- "box": the same integers as float32 in a `Box` with one bound for every entry, the
  largest entry's (as the environments gave them before "unit").
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from ..model.checks import check_choice
from .render import Rendered

OBSERVATIONS = ("unit", "multidiscrete", "box")
"""The observation forms: each entry scaled to [0, 1] in a float32 `Box`, integers in a
`MultiDiscrete`, or the integers as a float32 `Box` of one bound."""

ACTION_MASK = np.ones(2, np.int8)
ACTION_MASK.setflags(write=False)
"""The deciding boat's action mask: joining and balking are always allowed (read-only,
so that every info may hold this one array)."""

IGNORED_MASK = np.array([1, 0], np.int8)
IGNORED_MASK.setflags(write=False)
"""A boat's action mask in the parallel API when it is not deciding: its action is
ignored, and the mask leaves one action (0) so that a masked sampler still has one."""


ACTION_MASKS = ("info", "observation")
"""Where the boats' action masks are: in their infos only, or also in their observations
as PettingZoo's maskable environments give them (a dict of `observation` and
`action_mask`)."""


def masked_space(space: spaces.Space) -> spaces.Dict:
    """The space of an observation that holds its action mask.

    Parameters
    ----------
    space : gymnasium.spaces.Space
        The observation's own space.

    Returns
    -------
    gymnasium.spaces.Dict
        `{"observation": space, "action_mask": Box(0, 1, (2,), int8)}`.
    """
    return spaces.Dict({"observation": space,
                        "action_mask": spaces.Box(0, 1, (2,), np.int8)})


class Observer:
    """One form of a view whose entries take `nvec` values each (0 .. nvec - 1): its
    space, and the view as an element of it.

    Parameters
    ----------
    nvec : sequence of int
        The number of values of each entry (`Stepper.boat_nvec`, `Stepper.team_nvec`).
    observation : {"unit", "multidiscrete", "box"}
        The form (`OBSERVATIONS`).

    Raises
    ------
    ValueError
        If `observation` is not one of `OBSERVATIONS`.

    Examples
    --------
    >>> import numpy as np
    >>> observe = Observer([4, 7, 6], "unit")
    >>> observe(np.array([3, 6, 0])).tolist()
    [1.0, 1.0, 0.0]
    """

    def __init__(self, nvec, observation: str = "unit"):
        self.kind = check_choice("observation", observation, OBSERVATIONS)
        nvec = np.asarray(nvec, np.int64)
        self.nvec = nvec
        self._largest = np.maximum(nvec - 1, 1).astype(np.float32)
        if self.kind == "multidiscrete":
            self.space = spaces.MultiDiscrete(nvec)
        elif self.kind == "box":
            self.space = spaces.Box(0.0, float(nvec.max() - 1), (len(nvec),), np.float32)
        else:
            self.space = spaces.Box(0.0, 1.0, (len(nvec),), np.float32)

    def __call__(self, view: np.ndarray) -> np.ndarray:
        """`view` as an element of `space`.

        Parameters
        ----------
        view : numpy.ndarray
            An int64 view of `Stepper` (`boat_view`, `team_view`), or a stack of them
            (`boat_views`: one row each).

        Returns
        -------
        numpy.ndarray
            `view` itself ("multidiscrete"), a float32 copy ("box"), or a float32 copy
            with each entry divided by its largest value ("unit").
        """
        if self.kind == "multidiscrete":
            return view
        if self.kind == "box":
            return view.astype(np.float32)
        return view.astype(np.float32) / self._largest

    def integers(self, observation) -> np.ndarray:
        """The integer view an observation of `space` shows (the inverse of the call).

        Parameters
        ----------
        observation : array_like
            An element of `space` (or a stack of them).

        Returns
        -------
        numpy.ndarray
            int64: each entry's value, 0 .. nvec - 1.
        """
        observation = np.asarray(observation)
        if self.kind == "unit":
            observation = np.rint(observation * self._largest)
        return observation.astype(np.int64)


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


class Boats(Rendered):
    """What the AEC and parallel environments of the boats share: their spaces as
    PettingZoo's APIs ask for them (read from the `observation_spaces` and
    `action_spaces` dicts an environment fills by agent), and their rendering
    (`balking.env.render.Rendered`)."""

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

    def close(self):
        """Nothing to release: the episode's arrays go with the environment."""
