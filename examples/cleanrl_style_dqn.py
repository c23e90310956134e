"""A minimal CleanRL-style DQN loop in PyTorch on `GridVectorEnv`: one file, no framework,
next-step autoreset handled where the transitions are stored. Writes
docs/results/python-cleanrl-dqn-simple.md.

    pip install ./python torch
    python examples/cleanrl_style_dqn.py [TIMESTEPS]
"""

import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn

import rover_sim

# A network this small trains fastest on one thread (two threads on two cores spent half
# their time in the kernel here); the environments step in Rust on their own threads.
torch.set_num_threads(1)

TIMESTEPS = int(sys.argv[1]) if len(sys.argv) > 1 else 200_000
N, BATCH, GAMMA, LR = 8, 128, 0.99, 1e-3
torch.manual_seed(0)
rng = np.random.default_rng(0)

envs = rover_sim.GridVectorEnv(N, "simple", encoding="one-hot", random_endpoints=0.25)
dim = envs.single_observation_space.shape[0]
q = nn.Sequential(nn.Linear(dim, 128), nn.ReLU(), nn.Linear(128, 4))
target = nn.Sequential(nn.Linear(dim, 128), nn.ReLU(), nn.Linear(128, 4))
target.load_state_dict(q.state_dict())
opt = torch.optim.Adam(q.parameters(), lr=LR)

size = 100_000
buf_o, buf_n = np.zeros((size, dim), np.float32), np.zeros((size, dim), np.float32)
buf_a, buf_r, buf_d = np.zeros(size, np.int64), np.zeros(size, np.float32), np.zeros(size, np.float32)
count = 0

obs, _ = envs.reset(seed=0)
start = time.perf_counter()
ended = np.zeros(N, bool)
for step in range(0, TIMESTEPS, N):
    eps = max(0.05, 1.0 - step / (0.3 * TIMESTEPS))
    with torch.no_grad():
        greedy = q(torch.from_numpy(obs)).argmax(1).numpy()
    actions = np.where(rng.random(N) < eps, rng.integers(0, 4, N), greedy)
    nxt, rew, term, trunc, info = envs.step(actions)
    for i in np.flatnonzero(~ended):  # a step after an episode's end is a reset: not stored
        j = count % size
        buf_o[j], buf_a[j], buf_r[j], buf_n[j], buf_d[j] = obs[i], actions[i], rew[i], nxt[i], term[i]
        count += 1
    ended = term | trunc
    obs = nxt
    if count > 1000:
        idx = rng.integers(0, min(count, size), BATCH)
        o, a, r, n, d = (torch.from_numpy(x[idx]) for x in (buf_o, buf_a, buf_r, buf_n, buf_d))
        with torch.no_grad():
            y = r + GAMMA * (1 - d) * target(n).max(1).values
        loss = nn.functional.mse_loss(q(o).gather(1, a[:, None]).squeeze(1), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
    if step % 2000 < N:
        target.load_state_dict(q.state_dict())

seconds = time.perf_counter() - start
env = rover_sim.GridEnv("simple")
o, info = env.reset(seed=0)
for moves in range(1, 200):
    with torch.no_grad():
        o, _, te, tr, info = env.step(int(q(torch.from_numpy(o)[None]).argmax()))
    if te or tr:
        break
line = f"greedy path: {moves} moves, reached {info['is_success']} (A*: {info['astar_moves']})"
print(line)
text = f"""# A CleanRL-style DQN loop on `GridVectorEnv({N}, "simple")`

`python examples/cleanrl_style_dqn.py {TIMESTEPS}`: PyTorch {torch.__version__}, one hidden
layer of 128, batch {BATCH}, gamma {GAMMA}, lr {LR}, epsilon 1 -> 0.05 over 30%, target copied
every 2,000 steps, one-hot input, a quarter of the episodes from random endpoints;
{TIMESTEPS:,} environment steps in {seconds:.0f} s.

From the world's start: {line}.
"""
out = os.path.join(os.path.dirname(__file__), "..", "docs", "results", "python-cleanrl-dqn-simple.md")
with open(out, "w") as f:
    f.write(text)
