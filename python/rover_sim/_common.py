"""What the environments share: world names, seeds and the vector environments' Gymnasium
plumbing."""

from __future__ import annotations

import os
from typing import Any

import numpy as np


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
