"""The paper's grid task as Gymnasium environments: :class:`GridEnv` and
:class:`GridVectorEnv` (many environments stepped in Rust with the GIL released)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from . import _native
from ._common import RustVectorEnv, check_seed, world_name
from ._render import grid_rgb

_DOC_OPTIONS = """
    Args:
        world: a world file, a bundled world (``"simple"``, ``"complex"``, ...),
            ``"gen:KIND:S"``, or a set ``"gen:KIND:A..B"`` (each reset draws one of its worlds).
        encoding: what the agent observes: ``"one-hot"`` (default), ``"one-hot-neighbours"``,
            ``"coordinates"``, ``"local-patch"``, ``"whole-grid"``, ``"egocentric"``,
            ``"egocentric-guided"`` (patches 7 x 7), or a dict or JSON string such as
            ``{"kind": "egocentric", "k": 9, "movers": True}``. Only the egocentric
            encodings fit a set of worlds of different sizes.
        reward: the reward preset: ``"steps"`` (default: -0.05 a move, -0.75 into a wall,
            +1 at the goal), ``"shortest"``, ``"paper"`` or ``"time"`` (on a world with
            terrain each move weighted by the seconds it takes; ``"steps"`` elsewhere).
        random_endpoints: share of episodes that start and end at random free cells joined
            by a path, instead of the world's own start and goal.
        max_steps: truncate after this many steps (default: 4 x the episode's A* moves + 20).
        movers: step the world's movers with the agent; meeting one truncates the episode.
"""


def _encoding_arg(encoding: Any) -> str:
    if isinstance(encoding, dict):
        import json

        return json.dumps(encoding)
    if not isinstance(encoding, str):
        raise TypeError(f"encoding: expected a name, a dict or JSON, got {type(encoding).__name__}")
    return encoding


def _max_steps_arg(max_steps: Any) -> int | None:
    if max_steps is None:
        return None
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)):
        raise TypeError(f"max_steps: expected an integer or None, got {type(max_steps).__name__}")
    if max_steps < 1:
        raise ValueError(f"max_steps: must be between 1 and 10000000, got {max_steps}")
    return int(max_steps)


def _grid_kwargs(world, encoding, reward, random_endpoints, max_steps, movers) -> dict:
    return dict(
        world=world_name(world),
        encoding=_encoding_arg(encoding),
        reward=reward,
        random_endpoints=float(random_endpoints),
        max_steps=_max_steps_arg(max_steps),
        movers=bool(movers),
    )


class GridEnv(gymnasium.Env):
    __doc__ = (
        """The grid task of one world (or a set): four moves on the occupancy grid from the
    start to the goal. ``info`` holds the agent's ``cell`` (col, row), the move's ``event``
    (``"fresh"``, ``"revisit"``, ``"blocked"``, ``"off_grid"``, ``"goal"``, ``"mover_hit"``;
    None after a reset), ``astar_moves`` (the episode's A* length), ``is_success``,
    ``steps``, ``world`` (its index in the set) and ``goal``.
"""
        + _DOC_OPTIONS
        + """        render_mode: ``"ansi"`` (the map as text) or ``"rgb_array"``.
        record: log every episode to Rerun as it runs, in the command line's entity layout:
            an .rrd path (written when the environment is closed, complete or not at all)
            or a viewer's ``rerun+http://`` address."""
    )

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: Any = "simple",
        *,
        encoding: Any = "one-hot",
        reward: str = "steps",
        random_endpoints: float = 0.0,
        max_steps: int | None = None,
        movers: bool = False,
        render_mode: str | None = None,
        record: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: `{render_mode}` is not one of {self.metadata['render_modes']}"
            )
        self._core = _native.GridCore(
            **_grid_kwargs(world, encoding, reward, random_endpoints, max_steps, movers),
            record=None if record is None else str(record),
        )
        self.render_mode = render_mode
        self.observation_space = spaces.Box(-1.0, 1.0, (self._core.obs_dim,), np.float32)
        self.action_space = spaces.Discrete(4)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        seed = check_seed(seed)
        super().reset(seed=seed)
        return self._core.reset(seed)

    def step(self, action):
        return self._core.step(int(action))

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode")
            return None
        snapshot = self._core.snapshot()
        if self.render_mode == "ansi":
            return snapshot["ascii"]
        return grid_rgb(snapshot)

    def close(self):
        """Ends the recording, if any."""
        self._core.close()
        super().close()


class GridVectorEnv(RustVectorEnv):
    __doc__ = (
        """``num_envs`` grid tasks stepped together in Rust (rayon over the cores, the GIL
    released), with next-step autoreset: the step after an episode ends resets that
    environment, ignores its action and returns reward 0. Environment ``i`` of
    ``reset(seed=s)`` is seeded ``s + i``. ``info`` is a dict of arrays, one row per
    environment: ``cell`` and ``goal`` (n, 2), ``event`` (an index into
    :data:`rover_sim.EVENTS`, -1 for a reset), ``astar_moves``, ``is_success``, ``steps``,
    ``world`` and ``was_reset``.
"""
        + _DOC_OPTIONS
    )

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 16,
        world: Any = "simple",
        *,
        encoding: Any = "one-hot",
        reward: str = "steps",
        random_endpoints: float = 0.0,
        max_steps: int | None = None,
        movers: bool = False,
        autoreset: str = "next-step",
        render_mode: str | None = None,
    ):
        self._bind(
            _native.GridBatchCore, num_envs, autoreset, render_mode,
            **_grid_kwargs(world, encoding, reward, random_endpoints, max_steps, movers),
        )
        dim = self._core.obs_dim
        self.single_observation_space = spaces.Box(-1.0, 1.0, (dim,), np.float32)
        self.single_action_space = spaces.Discrete(4)
        self.observation_space = spaces.Box(-1.0, 1.0, (self.num_envs, dim), np.float32)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, 4))

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.int64).reshape(self.num_envs)
        return self._step(actions)

    def snapshot(self, i: int) -> dict:
        """Where things are in environment ``i`` (grid, visited cells, agent, movers)."""
        return self._core.snapshot(i)
