"""Steps per second of rover-sim's Python environments beside MiniGrid and IR-SIM, all with
random actions from Python in this one process (no rendering). Prints a Markdown table.

Every row steps through a table of actions drawn at random before the clock starts, so that
a row times its environment and not the drawing of actions (drawing a batch of 256 with
NumPy costs about as much as ten steps of rover-sim's grid task).

The rows take turns: ROUNDS rounds, each timing every row for about SECONDS, and a row's
figure is its median over the rounds, so that a machine that speeds up or slows down during
the run moves every row alike and leaves the ratios alone.

Usage: python bench.py [SECONDS] [ROUNDS]   (defaults: 1 s, 5 rounds)
"""

from __future__ import annotations

import os
import platform
import sys
import time

import numpy as np

SECONDS = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
ROUNDS = int(sys.argv[2]) if len(sys.argv) > 2 else 5
HERE = os.path.dirname(os.path.abspath(__file__))


def timed(step_batch, steps_per_call):
    """Calls `step_batch` for about SECONDS after a short warm-up; env steps per second."""
    end = time.perf_counter() + 0.2
    while time.perf_counter() < end:
        step_batch()
    calls, start = 0, time.perf_counter()
    end = start + SECONDS
    while True:
        for _ in range(16):
            step_batch()
        calls += 16
        now = time.perf_counter()
        if now >= end:
            return calls * steps_per_call / (now - start)


def cycle(draw, size=1024):
    """A function giving, call after call, `size` values of `draw()` drawn beforehand."""
    table = [draw() for _ in range(size)]
    state = {"i": 0}

    def next_value():
        state["i"] = (state["i"] + 1) % size
        return table[state["i"]]

    return next_value


def single(env):
    env.reset(seed=0)
    space = env.action_space
    space.seed(0)
    action = cycle(space.sample)

    def one():
        _, _, term, trunc, _ = env.step(action())
        if term or trunc:
            env.reset()

    return lambda: timed(one, 1)


def vector(venv):
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    shape, discrete = venv.action_space.shape, hasattr(venv.single_action_space, "n")

    def draw():
        return rng.integers(0, 4, shape) if discrete else rng.uniform(-1, 1, shape).astype(np.float32)

    actions = cycle(draw, 64)

    def one():
        venv.step(actions())

    return lambda: timed(one, venv.num_envs)


def bare_call(env):
    core = env.unwrapped._core
    return lambda: timed(lambda: core.obs_dim, 1)


def irsim_rate():
    import contextlib

    # IR-SIM says on stdout which plotting backends it could not load: keep the table clean.
    with contextlib.redirect_stdout(sys.stderr):
        import irsim

        env = irsim.make(os.path.join(HERE, "irsim-crossing.yaml"), display=False, headless=True,
                         log_level="ERROR")
    rng = np.random.default_rng(0)
    action = cycle(lambda: np.array([[rng.uniform(0, 1.0)], [rng.uniform(-2.0, 2.0)]]))

    # IR-SIM's world has no walls: a random walk leaves the 30 x 12 m field within a few
    # hundred steps, and out there, with nothing for the lidar to hit, a step costs half as
    # much. So an episode ends, as rover-sim's do, at the goal, at its time limit (1,000
    # steps of 0.1 s) or when the robot leaves the field, and every step is timed on it.
    steps = {"n": 0}

    def one():
        env.step(action())
        steps["n"] += 1
        x, y = env.robot.state[0, 0], env.robot.state[1, 0]
        if env.done() or steps["n"] >= 1000 or not (0 <= x <= 30 and 0 <= y <= 12):
            env.reset()
            steps["n"] = 0

    return lambda: timed(one, 1)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or platform.machine()


def main():
    import gymnasium

    import rover_sim

    rows = []

    def row(name, what, measure):
        rows.append((name, what, measure))

    ego = {"kind": "egocentric", "k": 7}
    row("rover_sim GridEnv('simple'), one-hot", "1 env", single(rover_sim.GridEnv("simple")))
    row("rover_sim GridEnv('simple'), egocentric", "1 env", single(rover_sim.GridEnv("simple", encoding=ego)))
    row("bare call into the extension (a getter)", "calls/s", bare_call(rover_sim.GridEnv("simple")))
    for n in (1, 16, 256):
        row(f"rover_sim GridVectorEnv({n}, 'simple'), egocentric", f"{n} env" + ("s" if n > 1 else ""),
            vector(rover_sim.GridVectorEnv(n, "simple", encoding=ego)))
    row("rover_sim DriveEnv('crossing'), 10 Hz, 90 beams", "1 env", single(rover_sim.DriveEnv("crossing")))
    for n in (16, 64):
        row(f"rover_sim DriveVectorEnv({n}, 'crossing'), 10 Hz, 90 beams", f"{n} env" + ("s" if n > 1 else ""),
            vector(rover_sim.DriveVectorEnv(n, "crossing")))
    try:
        import minigrid  # noqa: F401

        for env_id in ("MiniGrid-Empty-8x8-v0", "MiniGrid-FourRooms-v0"):
            row(f"MiniGrid {env_id}", "1 env", single(gymnasium.make(env_id)))
    except ImportError:
        print("minigrid is not installed: its rows are left out", file=sys.stderr)
    try:
        row("IR-SIM 'crossing'-like world, 90-beam lidar, 4 RVO movers", "1 env", irsim_rate())
    except ImportError:
        print("ir-sim is not installed: its row is left out", file=sys.stderr)

    rates = {name: [] for name, _, _ in rows}
    for round_ in range(ROUNDS):
        for name, _, measure in rows:
            rates[name].append(measure())
            print(f"round {round_ + 1}/{ROUNDS} {name:<60} {rates[name][-1]:>14,.0f} steps/s",
                  file=sys.stderr, flush=True)
    rows = [(name, what, float(np.median(rates[name]))) for name, what, _ in rows]
    grid_ref = next((r for n, _, r in rows if n.startswith("MiniGrid")), None)
    ir_ref = next((r for n, _, r in rows if n.startswith("IR-SIM")), None)
    print(f"Python {platform.python_version()}, {cpu_model()}, "
          f"{os.cpu_count()} cores; random actions drawn before the clock starts; "
          f"the median of {ROUNDS} rounds of {SECONDS:g} s a row.\n")
    print("| environment | batch | steps/s | x MiniGrid Empty-8x8 | x IR-SIM |")
    print("|---|---|---|---|---|")
    for name, what, rate in rows:
        a = f"{rate / grid_ref:,.0f}x" if grid_ref else "-"
        b = f"{rate / ir_ref:,.0f}x" if ir_ref else "-"
        print(f"| {name} | {what} | {rate:,.0f} | {a} | {b} |")


if __name__ == "__main__":
    main()
