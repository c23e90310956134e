"""DriveEnv and DriveVectorEnv: Gymnasium's checker, seeds, vector = singles, reaching a goal."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rover_sim


@pytest.mark.parametrize("kwargs", [{}, {"action": "wheels", "patch": 5, "beams": 36}])
def test_check_env_passes(kwargs):
    check_env(rover_sim.DriveEnv("crossing", render_mode="rgb_array", **kwargs), skip_render_check=False)


OPEN_FIELD = """World(name: "open", size: (10.0, 10.0), grid: (cols: 10, rows: 10),
    start: (1.5, 1.5), goal: (8.5, 8.5), obstacles: [])"""


def test_steering_at_the_goal_reaches_it_and_earns_the_goal_reward(tmp_path):
    world = tmp_path / "open.ron"
    world.write_text(OPEN_FIELD)
    env = rover_sim.DriveEnv(world)
    obs, info = env.reset(seed=0)
    bearing = env.unwrapped._core.beams + 1
    total = 0.0
    for _ in range(600):
        obs, r, term, trunc, info = env.step(np.array([0.6, np.clip(3 * obs[bearing], -1, 1)]))
        total += r
        if term or trunc:
            break
    assert term and info["is_success"] and info["distance"] < 0.5
    assert total > 10.0


def test_driving_into_a_wall_terminates_with_the_collision_penalty():
    env = rover_sim.DriveEnv("tiny", reward={"progress": 0.0, "time": 0.0})
    env.reset(seed=0)
    for _ in range(600):
        _, r, term, trunc, info = env.step(np.array([-1.0, 0.0]))
        if term or trunc:
            break
    assert term and not info["is_success"] and info["collisions"] >= 1 and r == -10.0


def trace(env, seed, steps=60):
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    out = [obs.copy()]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            obs, info = env.reset()
            out.append(obs.copy())
    return out


def test_a_seed_repeats_the_drive_movers_and_lidar_noise_included():
    make = lambda: rover_sim.DriveEnv("crossing", random_endpoints=1.0)
    a, b, c = trace(make(), 11), trace(make(), 11), trace(make(), 12)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not (len(a) == len(c) and all(np.array_equal(x, y) for x, y in zip(a, c)))


def test_a_vector_env_equals_single_envs_step_by_step_autoreset_included():
    n, kw = 4, dict(world="crossing", random_endpoints=1.0, time_limit=3.0)
    venv = rover_sim.DriveVectorEnv(n, **kw)
    singles = [rover_sim.DriveEnv(**kw) for _ in range(n)]
    obs, _ = venv.reset(seed=5)
    for i, env in enumerate(singles):
        assert np.array_equal(obs[i], env.reset(seed=5 + i)[0])
    rng = np.random.default_rng(1)
    pending, resets = [False] * n, 0
    for _ in range(70):
        actions = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        obs, rewards, term, trunc, info = venv.step(actions)
        for i, env in enumerate(singles):
            if pending[i]:
                o, _ = env.reset()
                r, te, tr = 0.0, False, False
                resets += 1
            else:
                o, r, te, tr, _ = env.step(actions[i])
            pending[i] = te or tr
            assert np.array_equal(obs[i], o)
            assert (rewards[i], term[i], trunc[i]) == (np.float32(r), te, tr)
    assert resets >= n, "3 s episodes of 0.1 s steps must have been reset within 70 steps"


def test_make_vec_builds_the_rust_vector_env():
    import gymnasium

    venv = gymnasium.make_vec("rover_sim/Drive-v0", num_envs=3, vectorization_mode="vector_entry_point",
                              world="crossing", beams=45)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (3, 45 + 4)
    obs, *_ = venv.step(venv.action_space.sample())
    assert venv.observation_space.contains(obs)
