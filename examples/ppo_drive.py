"""PPO (Stable-Baselines3) on `DriveVectorEnv`: an open world with a few movers, random starts
and goals; success rate against environment steps, judged on 100 seeds it never trained on.
Writes docs/results/python-ppo-drive.md.

    pip install ./python stable-baselines3
    python examples/ppo_drive.py [TIMESTEPS] [NUM_ENVS]
"""

import os
import sys
import time

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.vec_env import VecNormalize

import rover_sim

# A network this small trains fastest on one thread (two threads on two cores spent half
# their time in the kernel here); the environments step in Rust on their own threads.
torch.set_num_threads(1)
from rover_sim.sb3 import SB3VecEnv

TIMESTEPS = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
NUM_ENVS = int(sys.argv[2]) if len(sys.argv) > 2 else 16
WORLD = "crossing"
# The time limit is the environment's own: 3 x the episode's A* length at top speed + 10 s.
KW = dict(world=WORLD, random_endpoints=1.0, beams=36)
TEST_SEEDS = range(1_000_000, 1_000_100)
OUT = os.path.join(os.path.dirname(__file__), "..", "docs", "results", "python-ppo-drive.md")


def judge(model, norm):
    """(successes, collisions with rocks or walls, collisions with movers, time-outs) over
    the unseen seeds, greedily."""
    env = rover_sim.DriveEnv(**KW)
    ends = [0, 0, 0, 0]
    for seed in TEST_SEEDS:
        obs, _ = env.reset(seed=seed)
        while True:
            action, _ = model.predict(norm.normalize_obs(obs[None]), deterministic=True)
            obs, _, term, trunc, info = env.step(action[0])
            if term or trunc:
                if info["is_success"]:
                    ends[0] += 1
                elif info["mover_collisions"]:
                    ends[2] += 1
                elif term:
                    ends[1] += 1
                else:
                    ends[3] += 1
                break
    return ends


def main():
    check_env(rover_sim.DriveEnv(**KW))
    venv = VecNormalize(SB3VecEnv(rover_sim.DriveVectorEnv(NUM_ENVS, autoreset="same-step", **KW)),
                        norm_reward=True, clip_obs=10.0)
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=1024, learning_rate=3e-4, gamma=0.99,
                gae_lambda=0.95, ent_coef=0.0, policy_kwargs=dict(net_arch=[128, 128]), seed=0)
    rows, done, chunk = [], 0, TIMESTEPS // 8
    start = time.perf_counter()
    while done < TIMESTEPS:
        model.learn(chunk, reset_num_timesteps=False)
        done += chunk
        venv.training = False
        ends = judge(model, venv)
        venv.training = True
        rows.append((done, ends, time.perf_counter() - start))
        print(f"{done:>9,} steps: {ends[0]} of 100 unseen seeds reached", flush=True)
    table = "\n".join(f"| {n:,} | {e[0]}% | {e[1]} | {e[2]} | {e[3]} | {s:.0f} |" for n, e, s in rows)
    text = f"""# PPO on `DriveVectorEnv` among movers

`python examples/ppo_drive.py {TIMESTEPS} {NUM_ENVS}`: Stable-Baselines3 PPO (MlpPolicy 128-128,
n_steps 256 x {NUM_ENVS} envs, batch 1024, lr 3e-4, VecNormalize) on `{WORLD}` (three movers)
with random starts, headings and goals, a 36-beam lidar, 10 Hz twist control, episodes cut at
3 x the A* length at top speed + 10 s,
the default reward terms. Success: reaching the goal with no collision, judged greedily on
drive seeds {TEST_SEEDS.start}-{TEST_SEEDS.stop - 1}, which training never used.

| environment steps | success on 100 unseen seeds | hit a rock or wall | hit a mover | timed out | wall s |
|---|---|---|---|---|---|
{table}
"""
    with open(OUT, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
