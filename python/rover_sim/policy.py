"""A policy file saved by ``rover-sim train`` (or shipped in ``assets/policies/``), acting on
the observations of a :class:`~rover_sim.GridEnv` with the same encoding."""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _native


class Policy:
    """A trained Q-network: ``act(obs)`` is its greedy move.

    The environment must observe what the policy was trained on: make it with
    ``GridEnv(world, encoding=policy.encoding)`` (a one-hot policy also needs the grid it
    was trained on). TLS-DQN's tabu rule is not applied here: ``act`` is the plain argmax.
    """

    def __init__(self, core: Any):
        self._core = core

    @classmethod
    def load(cls, path: str | os.PathLike) -> "Policy":
        """Reads a ``policy.safetensors``; a missing file raises FileNotFoundError and a bad
        one ValueError, each with the command line's message."""
        return cls(_native.PolicyCore.load(os.fspath(path)))

    @property
    def encoding(self) -> dict:
        """The encoding it observes, as ``GridEnv(encoding=...)`` takes it."""
        return json.loads(self._core.encoding)

    @property
    def grid(self) -> tuple[int, int]:
        """The (cols, rows) of the grid it was trained on."""
        return self._core.grid

    @property
    def input_size(self) -> int | None:
        """The length of the observations it takes; ``None`` for the whole-map planner
        (``whole-map.safetensors``), which reads the whole grid, not an observation vector:
        its ``q_values`` raises ValueError (plan with it through ``rover-sim``)."""
        return self._core.input_size

    def q_values(self, obs) -> np.ndarray:
        """The Q-values of the four moves (up, down, left, right)."""
        obs = np.ascontiguousarray(obs, dtype=np.float32).reshape(-1)
        return np.asarray(self._core.q_values(obs), dtype=np.float32)

    def act(self, obs) -> int:
        """The greedy move for an observation (ties go to the first)."""
        return int(np.argmax(self.q_values(obs)))

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        """Stable-Baselines3's ``predict``: the greedy moves of one observation or a batch."""
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim == 1:
            return self.act(obs), state
        return np.array([self.act(o) for o in obs]), state
