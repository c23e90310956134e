"""What the environments share: world names, seeds and the vector environments' Gymnasium
plumbing (:class:`RustVectorEnv`)."""

from __future__ import annotations

import os
from typing import Any

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv


def world_name(world: Any) -> str:
    """The name the Rust side resolves: a path, a bundled world (``"simple"`` or
    ``"simple.ron"``), ``gen:KIND:S``, ``gen:KIND:A..B``, or several joined by commas."""
    if isinstance(world, os.PathLike):
        return os.fspath(world)
    if not isinstance(world, str):
        raise TypeError(f"world: expected a name or a path, got {type(world).__name__}")
    parts = []
    for part in world.split(","):
        bare = part and "/" not in part and "\\" not in part and not part.startswith("gen:")
        if bare and "." not in part and not os.path.exists(part):
            part += ".ron"
        parts.append(part)
    return ",".join(parts)


def check_seed(seed: Any) -> int | None:
    """A Gymnasium seed: None or a non-negative integer below 2**64."""
    if seed is None:
        return None
    if isinstance(seed, (bool, float)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed: expected an integer or None, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise ValueError(f"seed: must be between 0 and 2**64 - 1, got {seed}")
    return seed


_ALL_SET: dict[int, np.ndarray] = {}


def with_masks(info: dict) -> dict:
    """A vector info in Gymnasium's layout: each key beside a ``_key`` mask (all set; one
    read-only array per batch size, shared by the keys)."""
    out = {}
    for key, value in info.items():
        n = len(value)
        mask = _ALL_SET.get(n)
        if mask is None:
            mask = np.ones(n, dtype=bool)
            mask.setflags(write=False)
            _ALL_SET[n] = mask
        out[key] = value
        out["_" + key] = mask
    return out


class RustVectorEnv(VectorEnv):
    """What the two vector environments share: a batch core of the extension (``_core``)
    reset and stepped in one call each, infos in Gymnasium's layout, and same-step
    autoreset's final observations and infos (``_same_step``)."""

    _core: Any
    _same_step: bool

    def _bind(self, core_class, num_envs: Any, autoreset: str, render_mode: str | None, **options):
        """Makes the batch core of ``num_envs`` environments and sets what follows from it."""
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs: expected an integer, got {type(num_envs).__name__}")
        self._core = core_class(int(num_envs), autoreset=autoreset, **options)
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self._same_step = autoreset.replace("_", "-") == "same-step"
        if self._same_step:
            self.metadata = {**self.metadata, "autoreset_mode": AutoresetMode.SAME_STEP}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        seed = check_seed(seed)
        if seed is not None:
            self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(seed)
        obs, info = self._core.reset(seed)
        return obs, with_masks(info)

    def _step(self, actions: np.ndarray):
        obs, rewards, terminated, truncated, info, final_obs, final_info = self._core.step(actions)
        info = with_masks(info)
        if self._same_step:
            mask = final_info.pop("_final")
            info["final_obs"] = final_obs
            info["_final_obs"] = mask
            info["final_info"] = with_masks(final_info)
            info["_final_info"] = mask
        return obs, rewards, terminated, truncated, info
