"""Stable-Baselines3 DQN on rover-sim's grid task (`GridEnv("simple")`), then its greedy path
against A*. Writes docs/results/python-sb3-dqn-simple.md.

    pip install ./python stable-baselines3
    python examples/sb3_dqn_grid.py [TIMESTEPS] [SEED]
"""

import os
import sys
import time

import numpy as np
import torch
from stable_baselines3 import DQN
from stable_baselines3.common.env_checker import check_env

import rover_sim

# A network this small trains fastest on one thread (two threads on two cores spent half
# their time in the kernel here); the environments step in Rust on their own threads.
torch.set_num_threads(1)

TIMESTEPS = int(sys.argv[1]) if len(sys.argv) > 1 else 150_000
SEED = int(sys.argv[2]) if len(sys.argv) > 2 else 0
OUT = os.path.join(os.path.dirname(__file__), "..", "docs", "results", "python-sb3-dqn-simple.md")


def greedy_path(model, env):
    obs, info = env.reset(seed=0)
    moves, reached = 0, False
    for moves in range(1, 4 * info["astar_moves"] + 1):
        action, _ = model.predict(obs, deterministic=True)
        obs, _, term, trunc, info = env.step(int(action))
        if term or trunc:
            reached = info["is_success"]
            break
    return moves, reached, info["astar_moves"]


def main():
    check_env(rover_sim.GridEnv("simple"))
    # Exploring starts (random endpoints on a quarter of the episodes) let a one-hot learner
    # see the whole map, as rover-sim's own learners do.
    env = rover_sim.GridEnv("simple", encoding="one-hot", reward="steps", random_endpoints=0.25)
    model = DQN("MlpPolicy", env, learning_rate=1e-3, buffer_size=100_000, learning_starts=1000,
                batch_size=64, gamma=0.99, train_freq=1, target_update_interval=500,
                exploration_fraction=0.3, exploration_final_eps=0.05,
                policy_kwargs=dict(net_arch=[128]), seed=SEED, verbose=1)
    start = time.perf_counter()
    model.learn(TIMESTEPS, log_interval=200)
    seconds = time.perf_counter() - start
    moves, reached, optimum = greedy_path(model, rover_sim.GridEnv("simple"))
    verdict = "the A* optimum" if reached and moves == optimum else (
        f"{moves} moves, {moves - optimum} more than A*" if reached else "does not reach the goal")
    text = f"""# Stable-Baselines3 DQN on `GridEnv("simple")`

`python examples/sb3_dqn_grid.py {TIMESTEPS} {SEED}`: DQN (MlpPolicy, one hidden layer of 128,
lr 1e-3, batch 64, gamma 0.99, target update every 500 steps, epsilon 1 -> 0.05 over 30%),
one-hot input, the `steps` reward, a quarter of the episodes from random endpoints;
{TIMESTEPS:,} environment steps in {seconds:.0f} s.

Greedy path from the world's start (A*: {optimum} moves): **{verdict}**
(reached: {reached}, moves: {moves}).
"""
    with open(OUT, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
