"""Gymnasium ids of the environments: ``rover_sim/Grid-v0`` and ``rover_sim/Drive-v0``.
Registering twice is harmless (a subprocess vector environment imports this again)."""

import gymnasium

GRID_ID = "rover_sim/Grid-v0"
DRIVE_ID = "rover_sim/Drive-v0"


def register_envs() -> None:
    """Registers both ids with their single and vector entry points, once."""
    registry = gymnasium.envs.registration.registry
    for env_id, single, vector in (
        (GRID_ID, "rover_sim.grid:GridEnv", "rover_sim.grid:GridVectorEnv"),
        (DRIVE_ID, "rover_sim.drive:DriveEnv", "rover_sim.drive:DriveVectorEnv"),
    ):
        if env_id not in registry:
            gymnasium.register(
                id=env_id,
                entry_point=single,
                vector_entry_point=vector,
                # The environments enforce their own step and time limits.
                max_episode_steps=None,
                disable_env_checker=False,
            )
