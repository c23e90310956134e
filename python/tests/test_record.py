"""An environment's episodes recorded to an .rrd file from Python: complete after close(),
absent before, and read back by Rerun's own CLI (`rerun rrd verify`, `rerun rrd print`)."""

import os
import shutil
import subprocess

import numpy as np
import pytest

import rover_sim


def rerun_cli():
    path = os.environ.get("RERUN_BIN") or shutil.which("rerun")
    if path is None:
        if os.environ.get("ROVER_SIM_SKIP_RERUN") == "1":
            pytest.skip("ROVER_SIM_SKIP_RERUN=1")
        pytest.fail("no Rerun CLI: set RERUN_BIN to the `rerun` of `pip install rerun-sdk==0.36.3`")
    return path


@pytest.mark.parametrize("kind", ["drive", "grid"])
def test_a_recorded_episode_passes_rerun_rrd_verify(tmp_path, kind):
    rrd = tmp_path / f"{kind}.rrd"
    if kind == "drive":
        env = rover_sim.DriveEnv("crossing", record=rrd)
        action = lambda: np.array([0.5, 0.1], dtype=np.float32)
    else:
        env = rover_sim.GridEnv("simple", movers=False, record=rrd)
        action = lambda: env.action_space.sample()
    env.reset(seed=0)
    for _ in range(40):
        *_, term, trunc, _ = env.step(action())
        if term or trunc:
            env.reset()
    assert not rrd.exists(), "the file appears only once it is complete"
    env.close()
    assert rrd.stat().st_size > 0
    cli = rerun_cli()
    verified = subprocess.run([cli, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert "verified without error" in verified.stdout + verified.stderr, verified.stderr
    printed = subprocess.run([cli, "rrd", "print", str(rrd)], capture_output=True, text=True)
    text = printed.stdout + printed.stderr
    entities = {line.split(") - ")[1].split(" - ")[0] for line in text.splitlines() if line.startswith("Chunk(")}
    assert {"/world/obstacles", "/rover/body"} <= entities, entities
    if kind == "drive":
        assert {"/rover/lidar/points", "/movers/footprints", "/rover/trail"} <= entities, entities
    else:
        assert "/plan/path" in entities, entities
