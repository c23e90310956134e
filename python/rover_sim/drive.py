"""The rover in rapier2d under continuous control, as Gymnasium environments:
:class:`DriveEnv` and :class:`DriveVectorEnv` (many rovers, each in its own physics world,
stepped in Rust with the GIL released)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from . import _native
from ._common import RustVectorEnv, check_seed, world_name
from ._render import drive_rgb

_DOC_OPTIONS = """
    Observation (float32, every entry in [-1, 1]): the lidar's ranges over its range (the
    world's lidar, 90 beams all around unless ``beams`` says otherwise; noisy, seeded), the
    goal's distance over the arena's diagonal, its bearing from the heading over pi, the
    forward speed over the top wheel speed, the yaw rate over the top yaw rate, and with
    ``patch=k`` a k x k patch of the occupancy grid around the rover's cell (1 blocked).

    Action: ``Box(-1, 1, (2,))``: forward speed and yaw rate as shares of the rover's top
    speeds (``action="twist"``; a turn at full speed is scaled down to keep its radius), or
    the left and right wheel speeds (``action="wheels"``), held for one control period.

    Reward per step: ``progress`` x metres closer to the goal + ``time`` x seconds +
    ``collision`` per contact with a wall or obstacle + ``mover`` per contact with a mover +
    ``goal`` on arrival; defaults ``{"progress": 1.0, "time": -0.05, "collision": -10.0,
    "mover": -10.0, "goal": 10.0}``, and ``reward=`` replaces any of them.

    Args:
        world: a world file, a bundled world (``"crossing"``, ``"complex-dynamic"``, ...),
            ``"gen:KIND:S"`` or a set ``"gen:KIND:A..B"`` (each reset draws one).
        action: ``"twist"`` (default) or ``"wheels"``.
        control_hz: control steps per simulated second (default 10: six 1/60 s physics steps).
        beams: lidar beams (default: the world's).
        patch: side of the occupancy patch in cells (odd), or None for none.
        reward: weights of the reward's terms, as a dict.
        terminate_on_collision: end the episode at the first contact (default True).
        time_limit: simulated seconds before truncation (default: 3 x the A* path at top
            speed + 10 s).
        goal_radius: distance to the goal that counts as arrival, m (default: half a cell).
        random_endpoints: share of episodes with a random start, heading and goal (free
            cells joined by a path). Seeds set these, the movers and the lidar noise.
"""


def _drive_kwargs(world, action, control_hz, beams, patch, reward, terminate_on_collision,
                  time_limit, goal_radius, random_endpoints) -> dict:
    if reward is not None and not isinstance(reward, dict):
        raise TypeError(f"reward: expected a dict of weights, got {type(reward).__name__}")
    for name, value in (("beams", beams), ("patch", patch)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1):
            raise ValueError(f"{name}: expected a positive integer or None, got {value!r}")
    return dict(
        world=world_name(world),
        action=action,
        control_hz=float(control_hz),
        beams=None if beams is None else int(beams),
        patch=None if patch is None else int(patch),
        reward=reward,
        terminate_on_collision=bool(terminate_on_collision),
        time_limit=None if time_limit is None else float(time_limit),
        goal_radius=None if goal_radius is None else float(goal_radius),
        random_endpoints=float(random_endpoints),
    )


def _observation_bounds(dim: int, beams: int) -> tuple[np.ndarray, np.ndarray]:
    low = np.zeros(dim, dtype=np.float32)
    low[beams + 1 : beams + 4] = -1.0
    return low, np.ones(dim, dtype=np.float32)


class DriveEnv(gymnasium.Env):
    __doc__ = (
        """A differential-drive rover in a rapier2d world with rigid-body contacts and movers,
    driven to the goal. ``info`` holds the rover's ``pose`` (x, y, heading),
    ``forward_speed``, ``yaw_rate``, ``distance`` to the goal, simulated ``time``,
    ``is_success``, this step's ``collisions`` and ``mover_collisions``, ``world`` and
    ``goal`` (x, y).
"""
        + _DOC_OPTIONS
        + """        render_mode: ``"rgb_array"`` (a top-down picture).
        record: log every episode to Rerun as it runs, in the command line's entity layout:
            an .rrd path (written when the environment is closed, complete or not at all)
            or a viewer's ``rerun+http://`` address."""
    )

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        world: Any = "crossing",
        *,
        action: str = "twist",
        control_hz: float = 10.0,
        beams: int | None = None,
        patch: int | None = None,
        reward: dict | None = None,
        terminate_on_collision: bool = True,
        time_limit: float | None = None,
        goal_radius: float | None = None,
        random_endpoints: float = 0.0,
        render_mode: str | None = None,
        record: str | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: `{render_mode}` is not one of {self.metadata['render_modes']}"
            )
        self._core = _native.DriveCore(
            **_drive_kwargs(world, action, control_hz, beams, patch, reward,
                            terminate_on_collision, time_limit, goal_radius, random_endpoints),
            record=None if record is None else str(record),
        )
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": float(control_hz)}
        low, high = _observation_bounds(self._core.obs_dim, self._core.beams)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        seed = check_seed(seed)
        super().reset(seed=seed)
        return self._core.reset(seed)

    def step(self, action):
        action = np.ascontiguousarray(action, dtype=np.float32).reshape(-1)
        return self._core.step(action)

    def render(self):
        if self.render_mode is None:
            gymnasium.logger.warn("render() called without a render_mode")
            return None
        return drive_rgb(self._core.snapshot())

    def close(self):
        """Ends the recording, if any."""
        self._core.close()
        super().close()


class DriveVectorEnv(RustVectorEnv):
    __doc__ = (
        """``num_envs`` rovers, each in its own rapier2d world, stepped together in Rust
    (rayon over the cores, the GIL released; Ctrl-C is honoured between physics steps),
    with next-step autoreset: the step after an episode ends resets that environment,
    ignores its action and returns reward 0. Environment ``i`` of ``reset(seed=s)`` is
    seeded ``s + i``. ``info`` is a dict of arrays, one row per environment, with the keys
    of :class:`DriveEnv`'s info and ``was_reset``.
"""
        + _DOC_OPTIONS
    )

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 16,
        world: Any = "crossing",
        *,
        action: str = "twist",
        control_hz: float = 10.0,
        beams: int | None = None,
        patch: int | None = None,
        reward: dict | None = None,
        terminate_on_collision: bool = True,
        time_limit: float | None = None,
        goal_radius: float | None = None,
        random_endpoints: float = 0.0,
        autoreset: str = "next-step",
        render_mode: str | None = None,
    ):
        self._bind(
            _native.DriveBatchCore, num_envs, autoreset, render_mode,
            **_drive_kwargs(world, action, control_hz, beams, patch, reward,
                            terminate_on_collision, time_limit, goal_radius, random_endpoints),
        )
        dim = self._core.obs_dim
        low, high = _observation_bounds(dim, self._core.beams)
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = spaces.Box(
            np.tile(low, (self.num_envs, 1)), np.tile(high, (self.num_envs, 1)), dtype=np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, (self.num_envs, 2), np.float32)

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.float32).reshape(self.num_envs, 2)
        return self._step(actions)

    def snapshot(self, i: int) -> dict:
        """Where things are in environment ``i`` (rover, movers, last lidar hits)."""
        return self._core.snapshot(i)
