"""Stable-Baselines3's ``VecEnv`` over a rover-sim vector environment (SB3 does not take
Gymnasium vector environments). Needs ``stable-baselines3`` installed::

    from rover_sim.sb3 import SB3VecEnv
    venv = SB3VecEnv(rover_sim.DriveVectorEnv(8, "crossing", autoreset="same-step"))

The vector environment must reset in the same step (``autoreset="same-step"``), as SB3
expects: each ended episode's last observation is in ``infos[i]["terminal_observation"]``
and a cut-off is marked ``infos[i]["TimeLimit.truncated"]``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .drive import DriveVectorEnv
from .grid import GridVectorEnv


def _row(info: dict, i: int) -> dict:
    return {k: v[i] for k, v in info.items() if not k.startswith("_")}


class SB3VecEnv(VecEnv):
    """A :class:`~rover_sim.GridVectorEnv` or :class:`~rover_sim.DriveVectorEnv` as SB3's
    ``VecEnv`` (one ``step`` of the vector environment per ``step_wait``)."""

    def __init__(self, venv: GridVectorEnv | DriveVectorEnv):
        if not venv._same_step:
            raise ValueError(
                "autoreset: SB3VecEnv needs a vector environment made with autoreset=\"same-step\""
            )
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions = None

    def reset(self):
        seed = self._seeds[0] if self._seeds and self._seeds[0] is not None else None
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        infos = []
        final_info = info.get("final_info")
        for i in range(self.num_envs):
            if dones[i]:
                row = _row(final_info, i)
                row["terminal_observation"] = info["final_obs"][i]
                row["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            else:
                row = _row({k: v for k, v in info.items() if k not in ("final_obs", "final_info")}, i)
            row["is_success"] = bool(row.get("is_success", False))
            infos.append(row)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list:
        return [getattr(self.venv, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *args, indices: Any = None, **kwargs) -> list:
        return [getattr(self.venv, method_name)(*args, **kwargs)] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list:
        return [False] * len(self._get_indices(indices))
