"""rover-sim from Python: Gymnasium environments of the IDDQN paper's grid task and of a
differential-drive rover in rapier2d physics, stepped in Rust.

    >>> import rover_sim
    >>> env = rover_sim.GridEnv("simple")
    >>> obs, info = env.reset(seed=0)

Environments:

* :class:`GridEnv` / :class:`GridVectorEnv` - the grid task (``Discrete(4)`` moves).
* :class:`DriveEnv` / :class:`DriveVectorEnv` - the rover under continuous control
  (lidar and goal in, twist or wheel speeds out).
* :class:`Policy` - a policy file saved by ``rover-sim train`` (or shipped), to act in a
  matching :class:`GridEnv`.

``import rover_sim`` registers ``rover_sim/Grid-v0`` and ``rover_sim/Drive-v0`` with
Gymnasium, so ``gymnasium.make`` and ``gymnasium.make_vec`` work too.
"""

from ._native import event_names as _event_names
from .drive import DriveEnv, DriveVectorEnv
from .grid import GridEnv, GridVectorEnv
from .policy import Policy
from .registration import register_envs

#: The grid's move events; a :class:`GridVectorEnv`'s ``info["event"]`` is an index into
#: this tuple (-1 where the step was a reset).
EVENTS = tuple(_event_names())

__all__ = [
    "DriveEnv",
    "DriveVectorEnv",
    "EVENTS",
    "GridEnv",
    "GridVectorEnv",
    "Policy",
    "register_envs",
]
__version__ = "0.1.0"

register_envs()
