"""GridEnv and GridVectorEnv: Gymnasium's checker, seeds, the A* return, vector = singles."""

import json
import subprocess

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rover_sim

MOVES = {(0, 1): 0, (0, -1): 1, (-1, 0): 2, (1, 0): 3}


@pytest.mark.parametrize("render_mode", [None, "ansi", "rgb_array"])
def test_check_env_passes(render_mode):
    check_env(rover_sim.GridEnv("simple", render_mode=render_mode), skip_render_check=False)


def test_check_env_passes_on_a_set_with_egocentric_input_and_random_endpoints():
    env = rover_sim.GridEnv("gen:rocks:0..3", encoding="egocentric", random_endpoints=1.0)
    check_env(env)


def astar_path(cli, world):
    out = subprocess.run([str(cli), "grid", "--world", world, "--json"], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("world", ["simple", "complex"])
def test_the_astar_path_returns_what_the_cli_reports(cli, world):
    report = astar_path(cli, f"{world}.ron")
    path = report["astar_path"]
    for reward in ("paper", "steps"):
        env = rover_sim.GridEnv(world, reward=reward)
        obs, info = env.reset(seed=0)
        assert info["astar_moves"] == report["shortest_path"] == len(path) - 1
        total = 0.0
        for (c0, r0), (c1, r1) in zip(path, path[1:]):
            obs, r, terminated, truncated, info = env.step(MOVES[(c1 - c0, r1 - r0)])
            total += r
            assert info["cell"] == (c1, r1)
        assert terminated and not truncated and info["is_success"] and info["event"] == "goal"
        assert total == pytest.approx(report["astar_return"][reward], abs=1e-5)


def test_on_terrain_the_time_reward_charges_each_move_its_seconds(cli):
    report = astar_path(cli, "meadow.ron")
    costs = report["cell_costs"]["seconds_per_metre"]
    quickest = min(c for row in costs for c in row if c is not None)
    env = rover_sim.GridEnv("meadow", reward="time")
    env.reset(seed=0)
    path = report["fastest_path"]
    for (c0, r0), (c1, r1) in zip(path, path[1:-1]):
        _, r, _, _, info = env.step(MOVES[(c1 - c0, r1 - r0)])
        assert r == pytest.approx(-0.05 * costs[r1][c1] / quickest, rel=1e-5)
    assert report["terrain"]["fastest_path"] == len(path) - 1
    # The same world under `steps` charges every move alike.
    steps = rover_sim.GridEnv("meadow", reward="steps")
    steps.reset(seed=0)
    assert steps.step(0)[1] == pytest.approx(-0.05)


def test_the_egocentric_input_can_show_the_grounds_pace():
    env = rover_sim.GridEnv("meadow", encoding={"kind": "egocentric", "k": 3, "terrain": True})
    obs, info = env.reset(seed=0)
    assert obs.shape == (4 * 9 + 12,)
    pace = obs[3 * 9 + 12:]
    # The start (1, 4) on grass: its own cell and its free neighbours are slower than the
    # gravel track, the fastest ground here.
    assert 0.8 < pace[4] < 1.0
    plain = rover_sim.GridEnv("meadow", encoding={"kind": "egocentric", "k": 3})
    assert plain.reset(seed=0)[0].shape == (3 * 9 + 12,)


def rollout(env, seed, steps=300):
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    trace = [(obs.copy(), info["cell"], info["goal"])]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(rng.integers(4)))
        trace.append((obs.copy(), r, term, trunc, info["cell"]))
        if term or trunc:
            obs, info = env.reset()
            trace.append((obs.copy(), info["cell"], info["goal"]))
    return trace


def same(a, b):
    return all(
        all(np.array_equal(x, y) if isinstance(x, np.ndarray) else x == y for x, y in zip(s, t))
        for s, t in zip(a, b)
    ) and len(a) == len(b)


def test_a_seed_repeats_the_trajectory_and_another_seed_does_not():
    make = lambda: rover_sim.GridEnv("gen:maze:0..5", encoding="egocentric", random_endpoints=0.5)
    assert same(rollout(make(), 7), rollout(make(), 7))
    assert not same(rollout(make(), 7), rollout(make(), 8))


def test_movers_on_the_grid_end_episodes_and_repeat_with_the_seed():
    make = lambda: rover_sim.GridEnv("crossing", movers=True, encoding={"kind": "egocentric", "k": 7, "movers": True})
    a, b = rollout(make(), 3, 2000), rollout(make(), 3, 2000)
    assert same(a, b)
    env = make()
    env.reset(seed=1)
    events = set()
    for _ in range(5000):
        _, _, term, trunc, info = env.step(env.action_space.sample())
        events.add(info["event"])
        if term or trunc:
            env.reset()
    assert "mover_hit" in events


@pytest.mark.parametrize("autoreset", ["next-step", "same-step"])
def test_a_vector_env_equals_single_envs_step_by_step(autoreset):
    n, kw = 6, dict(world="gen:rooms:0..4", encoding="egocentric", random_endpoints=1.0, max_steps=12)
    venv = rover_sim.GridVectorEnv(n, autoreset=autoreset, **kw)
    singles = [rover_sim.GridEnv(**kw) for _ in range(n)]
    obs, info = venv.reset(seed=100)
    for i, env in enumerate(singles):
        o, inf = env.reset(seed=100 + i)
        assert np.array_equal(obs[i], o) and tuple(info["cell"][i]) == inf["cell"]
    pending = [False] * n
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(80):
        actions = rng.integers(0, 4, n)
        obs, rewards, term, trunc, info = venv.step(actions)
        for i, env in enumerate(singles):
            if autoreset == "next-step" and pending[i]:
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
                assert info["was_reset"][i]
            else:
                o, r, te, tr, inf = env.step(int(actions[i]))
                if autoreset == "same-step" and (te or tr):
                    assert np.array_equal(info["final_obs"][i], o)
                    assert info["final_info"]["steps"][i] == inf["steps"]
                    o, inf = env.reset()
                    resets += 1
            pending[i] = te or tr
            assert np.array_equal(obs[i], o)
            assert (rewards[i], term[i], trunc[i]) == (np.float32(r), te, tr)
            assert tuple(info["cell"][i]) == inf["cell"]
    assert resets >= n, "episodes of at most 12 steps must have been reset"


def test_gymnasium_make_and_make_vec():
    env = gymnasium.make("rover_sim/Grid-v0", world="simple")
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape
    venv = gymnasium.make_vec("rover_sim/Grid-v0", num_envs=8, vectorization_mode="vector_entry_point",
                              world="simple")
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (8, 625) and isinstance(venv.unwrapped, rover_sim.GridVectorEnv)
    rover_sim.register_envs()  # a second time is harmless
    assert "rover_sim/Grid-v0" in gymnasium.registry


def test_ansi_and_rgb_renders_show_the_agent():
    env = rover_sim.GridEnv("simple", render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert text.count("A") == 1 and text.count("G") == 1 and len(text.splitlines()) == 25
    env = rover_sim.GridEnv("simple", render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    assert image.shape == (200, 200, 3) and image.dtype == np.uint8


def test_the_shipped_simple_policy_plans_the_optimum():
    policy = rover_sim.Policy.load(rover_sim_root() / "assets" / "policies" / "simple.safetensors")
    env = rover_sim.GridEnv("simple", encoding=policy.encoding)
    obs, info = env.reset(seed=0)
    assert policy.input_size == obs.shape[0]
    for moves in range(1, 200):
        obs, _, term, trunc, info = env.step(policy.act(obs))
        if term or trunc:
            break
    assert info["is_success"] and moves == info["astar_moves"]


def test_the_whole_map_observation_and_policy_say_what_they_are():
    env = rover_sim.GridEnv("simple", encoding="whole-map")
    obs, info = env.reset(seed=0)
    # Three 25 x 25 layers: blocked cells, the goal, the agent.
    assert obs.shape == (3 * 25 * 25,)
    assert obs[625:1250].sum() == 1 and obs[1250:].sum() == 1
    policy = rover_sim.Policy.load(rover_sim_root() / "assets" / "policies" / "whole-map.safetensors")
    assert policy.encoding == {"kind": "whole-map"} and policy.input_size is None
    with pytest.raises(ValueError, match="reads the whole grid"):
        policy.q_values(obs)


def rover_sim_root():
    from conftest import REPO

    return REPO
