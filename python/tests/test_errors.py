"""Bad input raises with the command line's one-line message; a panic or Ctrl-C never takes
the interpreter down."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import rover_sim
from rover_sim import _native


def test_a_missing_world_is_file_not_found_naming_it():
    with pytest.raises(FileNotFoundError, match="no-such-world.ron"):
        rover_sim.GridEnv("no-such-world")
    with pytest.raises(FileNotFoundError, match="nowhere/x.ron"):
        rover_sim.DriveEnv("nowhere/x.ron")


def test_a_broken_world_file_names_the_line(tmp_path):
    path = tmp_path / "broken.ron"
    path.write_text("World(\n  name: \"b\",\n  size: (10.0, oops),\n)\n")
    with pytest.raises(ValueError, match=r"broken.ron: line 3"):
        rover_sim.GridEnv(str(path))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(encoding="two-hot"), "encoding: `two-hot` is not an encoding"),
        (dict(encoding={"kind": "egocentric", "k": 4}), "encoding: encoding.k must be odd"),
        (dict(reward="fastest"), "reward: `fastest` is not a reward preset"),
        (dict(random_endpoints=1.5), r"random_endpoints: must be in \[0, 1\], got 1.5"),
        (dict(max_steps=0), "max_steps: must be between 1"),
        (dict(movers=True), "movers: simple.ron has no movers"),
        (dict(world="gen:nope:1"), "no generator `nope`"),
        (dict(world="gen:rocks:5..5"), "the range 5..5 is empty"),
        (dict(world="simple,complex"), "encoding: .* depends on the grid's size"),
    ],
)
def test_bad_grid_options_raise_value_error_with_the_message(kwargs, message):
    kwargs = {"world": "simple", **kwargs}
    with pytest.raises(ValueError, match=message):
        rover_sim.GridEnv(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(action="throttle"), "action: `throttle` is not an action mode"),
        (dict(control_hz=0.0), "control_hz: must be between 0.01 and 60"),
        (dict(beams=5000), "beams: must be between 1 and 4096"),
        (dict(patch=4), "patch: must be odd"),
        (dict(reward={"speed": 1.0}), "reward: no term `speed`"),
        (dict(reward={"goal": float("nan")}), "reward: goal must be a finite number"),
        (dict(time_limit=-1.0), "time_limit: must be positive"),
    ],
)
def test_bad_drive_options_raise_value_error_with_the_message(kwargs, message):
    with pytest.raises(ValueError, match=message):
        rover_sim.DriveEnv("crossing", **kwargs)


def test_bad_actions_and_sizes_raise():
    env = rover_sim.GridEnv("simple")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action: must be 0, 1, 2 or 3, got 4"):
        env.step(4)
    venv = rover_sim.GridVectorEnv(2, "simple")
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="actions: each must be 0, 1, 2 or 3, got -1"):
        venv.step(np.array([0, -1]))
    with pytest.raises(ValueError, match="num_envs: must be between 1 and 65536, got 0"):
        rover_sim.GridVectorEnv(0, "simple")
    with pytest.raises(ValueError, match="seed: must be between 0"):
        env.reset(seed=-1)
    with pytest.raises(FileNotFoundError, match="missing.safetensors"):
        rover_sim.Policy.load("missing.safetensors")


def test_a_rust_panic_is_a_python_exception_not_an_abort():
    with pytest.raises(BaseException, match="a panic raised on purpose"):
        _native._panic_for_test()
    assert rover_sim.GridEnv("simple").reset(seed=0)[0].sum() == 1.0


LONG_STEP = """
import signal, sys, time, numpy as np, rover_sim
# A process started in the background by a shell without job control inherits SIGINT ignored,
# and Python then installs no handler for it: Ctrl-C must be the user's, whoever started us.
signal.signal(signal.SIGINT, signal.default_int_handler)
# 0.01 Hz control: each step is 6,000 physics steps in each of 128 worlds (seconds).
venv = rover_sim.DriveVectorEnv(128, "crossing", control_hz=0.01, terminate_on_collision=False,
                                time_limit=1000.0)
venv.reset(seed=0)
print("stepping", flush=True)
start = time.monotonic()
try:
    venv.step(np.zeros((128, 2), dtype=np.float32))
    print("finished", time.monotonic() - start, flush=True)
except KeyboardInterrupt:
    print("interrupted", time.monotonic() - start, flush=True)
"""


def test_ctrl_c_during_a_long_vector_step_is_honoured():
    proc = subprocess.Popen([sys.executable, "-c", LONG_STEP], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "stepping"
    time.sleep(0.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=60)
    waited = time.monotonic() - sent
    assert out.startswith("interrupted"), out
    assert waited < 5.0, f"took {waited:.1f} s to stop"
