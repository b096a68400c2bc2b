"""Pictures of an episode's state: what `render()` returns with `render_mode="rgb_array"`.

`scene(stepper)` reads the state of a `balking.simulation.external.Stepper` (each boat's
status and tasks left, the deciding boat and its event, the requests queued and those in
service); `frame(scene)` draws it with numpy alone, as an (H, W, 3) uint8 array:

- a row of boats, each a box coloured by its status (green autonomy, orange waiting, red
  failed; grey once its tasks are done) holding its status letter, its tasks left and a
  bar of them; the deciding boat framed in yellow, its event type (E1, E2, ...) above it;
- below, the operator's queue, the first request nearest the operator, each request a
  box of its kind's colour (orange a join's request, red a repair) holding its boat's
  number, and the operator(s), blue, each holding the boat it serves.
"""

from __future__ import annotations

from collections import namedtuple

import gymnasium
import numpy as np

from ..model import kernel

RENDER_MODES = ("ansi", "human", "rgb_array")
"""The render modes of every environment: text returned, text printed at each step, and
a picture returned."""

RENDER_FPS = 4
"""Frames per second of a replay (Gymnasium's `render_fps`): a decision a quarter of a
second, slow enough to read the boats' numbers."""

Scene = namedtuple("Scene", "status tasks max_tasks boat event queue served decision "
                            "episode_events")
"""An episode's state as drawn: each boat's `status` (0 A, 1 W, 2 F) and `tasks` left, the
most tasks a boat has (`max_tasks`), the deciding `boat` and its `event` (-1 if none),
the `queue` of (boat, kind) requests in order (kind 1 a join's request, 2 a repair), the
request each operator serves (`served`: one entry per operator, (boat, kind) or None),
and the `decision` index of `episode_events`."""

_GLYPHS = {
    "0": ("111", "101", "101", "101", "111"), "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"), "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"), "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"), "7": ("111", "001", "010", "010", "010"),
    "8": ("111", "101", "111", "101", "111"), "9": ("111", "101", "111", "001", "111"),
    "A": ("010", "101", "111", "101", "101"), "W": ("10001", "10001", "10101", "10101", "01010"),
    "F": ("111", "100", "110", "100", "100"), "E": ("111", "100", "110", "100", "111"),
    "D": ("110", "101", "101", "101", "110"),
}
"""A pixel font of the characters the pictures write (5 rows, 3 columns but W's 5)."""

COLOURS = {"background": (250, 250, 250), "A": (76, 175, 80), "W": (255, 152, 0),
            "F": (229, 57, 53), "D": (158, 158, 158), "operator": (30, 136, 229),
            "slot": (224, 224, 224), "text": (20, 20, 20), "deciding": (255, 235, 59),
            "bar": (255, 255, 255)}
"""The pictures' colours (RGB): of a boat by its status letter (A, W, F; D done), of a
request by its kind's letter (W a join's, F a repair), the operator's frame and idle
inside, an empty queue slot, the text, the deciding boat's frame, the bar of tasks left."""

_SCALE = 3  # screen pixels per font pixel
_BOAT_W, _BOAT_H, _GAP = 48, 60, 8
_SLOT = 36
_TOP = 24  # room above the boats for the deciding boat's event


def n_operators(scenario) -> int:
    """The operators of `scenario` (`Scenario.n_operators`).

    Parameters
    ----------
    scenario : Scenario
        The model.

    Returns
    -------
    int
        The number of operators serving the queue, as the pictures draw them.
    """
    return scenario.n_operators


def scene(stepper) -> Scene:
    """What `frame` draws of the state of `stepper`.

    Parameters
    ----------
    stepper : balking.simulation.external.Stepper
        The episode (before its first `start`, its initial state).

    Returns
    -------
    Scene
        The state, copied out of the episode's buffers.
    """
    sim = stepper.sim
    ints = sim.ints
    capacity = len(sim.queue)
    head, queued = ints.item(kernel.I_HEAD), ints.item(kernel.I_QUEUED)
    queue = tuple((int(sim.queue[(head + k) % capacity, kernel.Q_BOAT]),
                   int(sim.queue[(head + k) % capacity, kernel.Q_KIND]))
                  for k in range(queued))
    served = kernel.in_service(ints)
    served += [None] * (n_operators(stepper.scenario) - len(served))
    deciding = not stepper.over
    return Scene(status=sim.boats[:, kernel.STATUS].copy(), tasks=stepper.tasks().copy(),
                 max_tasks=max(stepper.scenario.tasks),
                 boat=stepper.boat if deciding else -1,
                 event=stepper.event if deciding else -1, queue=queue, served=tuple(served),
                 decision=stepper.decision, episode_events=stepper.scenario.episode_events)


def _text(canvas: np.ndarray, text: str, top: int, left: int, colour) -> None:
    """Write `text` in the pixel font with its top-left corner at (top, left)."""
    x = left
    for char in text:
        glyph = np.array([[c == "1" for c in row] for row in _GLYPHS[char]])
        block = np.kron(glyph, np.ones((_SCALE, _SCALE), bool))
        region = canvas[top:top + block.shape[0], x:x + block.shape[1]]
        region[block[:region.shape[0], :region.shape[1]]] = colour
        x += block.shape[1] + _SCALE


def _box(canvas, top, left, height, width, colour, border=None) -> None:
    """A filled rectangle, with a 3-pixel `border` of another colour if given."""
    canvas[top:top + height, left:left + width] = border or colour
    if border:
        canvas[top + 3:top + height - 3, left + 3:left + width - 3] = colour


def frame(state: Scene) -> np.ndarray:
    """The picture of `state`.

    Parameters
    ----------
    state : Scene
        What `scene` read.

    Returns
    -------
    numpy.ndarray
        uint8, shape (H, W, 3): RGB, its size set by the number of boats, the queue's
        capacity (one slot per boat) and the number of operators.
    """
    c = COLOURS
    n, operators = len(state.status), len(state.served)
    row_w = _GAP + n * (_BOAT_W + _GAP)
    queue_w = _GAP + n * (_SLOT + _GAP // 2) + _GAP + operators * (_BOAT_W + _GAP)
    width = max(row_w, queue_w)
    queue_top = _TOP + _BOAT_H + 2 * _GAP
    height = queue_top + _BOAT_H + 2 * _GAP
    canvas = np.empty((height, width, 3), np.uint8)
    canvas[:] = c["background"]
    for b in range(n):
        left = _GAP + b * (_BOAT_W + _GAP)
        name = "D" if state.tasks[b] == 0 else "AWF"[state.status[b]]
        border = c["deciding"] if b == state.boat else c["text"]
        _box(canvas, _TOP, left, _BOAT_H, _BOAT_W, c[name], border)
        _text(canvas, f"{name}{int(state.tasks[b]) % 100}", _TOP + 8, left + 8, c["text"])
        bar = int(round((_BOAT_W - 16) * state.tasks[b] / max(state.max_tasks, 1)))
        canvas[_TOP + _BOAT_H - 16:_TOP + _BOAT_H - 8, left + 8:left + 8 + bar] = c["bar"]
        if b == state.boat:
            _text(canvas, f"E{state.event + 1}", 4, left + 8, c["text"])
    # The queue, its first request beside the operators on the right.
    right = width - _GAP - operators * (_BOAT_W + _GAP)
    slot_top = queue_top + (_BOAT_H - _SLOT) // 2
    for k in range(n):
        left = right - (k + 1) * (_SLOT + _GAP // 2)
        if k < len(state.queue):
            boat, kind = state.queue[k]
            _box(canvas, slot_top, left, _SLOT, _SLOT, c["AWF"[kind]], c["text"])
            _text(canvas, str(boat % 100), slot_top + 10, left + 8, c["text"])
        else:
            _box(canvas, slot_top, left, _SLOT, _SLOT, c["slot"])
    for j, request in enumerate(state.served):
        left = right + _GAP + j * (_BOAT_W + _GAP)
        inside = c["AWF"[request[1]]] if request else c["operator"]
        _box(canvas, queue_top, left, _BOAT_H, _BOAT_W, inside, c["operator"])
        if request:
            _text(canvas, str(request[0] % 100), queue_top + 8, left + 8, c["text"])
    # The episode's progress: a bar of the decisions made along the bottom edge.
    done = int(round(width * state.decision / max(state.episode_events, 1)))
    canvas[height - 4:, :min(done, width)] = c["operator"]
    return canvas


def render(stepper, render_mode: str | None):
    """What an environment's `render()` returns under `render_mode`.

    Parameters
    ----------
    stepper : balking.simulation.external.Stepper
        The environment's episode.
    render_mode : {None, "ansi", "human", "rgb_array"}
        The environment's mode (checked when it was made).

    Returns
    -------
    str, numpy.ndarray or None
        The state as one line of text ("ansi"), as `frame`'s picture ("rgb_array"), or
        None: "human" prints the line (as the environments do at each step), and without
        a mode Gymnasium's warning is given.
    """
    if render_mode is None:
        gymnasium.logger.warn("render() was called without a render_mode")
        return None
    if render_mode == "rgb_array":
        return frame(scene(stepper))
    if render_mode == "human":
        print(stepper.text())
        return None
    return stepper.text()


class Rendered:
    """What every environment's rendering shares: `render()` and `n_operators`, from the
    episode's `Stepper` (`_episode`) under the environment's `render_mode`."""

    @property
    def n_operators(self) -> int:
        """The operators serving the boats' queue (as the pictures draw them)."""
        return n_operators(self._episode.scenario)

    def render(self):
        """The state as text or a picture (and a warning if no `render_mode` was given).

        Returns
        -------
        str, numpy.ndarray or None
            "ansi": the time, the decisions, each boat's status and tasks left, the
            operator's queue and the team reward, as text ("human" prints it and returns
            None); "rgb_array": the boats, the queue and the operator(s) as an (H, W, 3)
            uint8 picture (`frame`); None without a `render_mode`.
        """
        return render(self._episode, self.render_mode)


__all__ = ["COLOURS", "Rendered", "RENDER_FPS", "RENDER_MODES", "Scene", "frame", "n_operators", "render",
           "scene"]
