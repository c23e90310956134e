#!/usr/bin/env python3
"""Success of A* repaired while driving (`rover-sim drive --replan`) on the bundled worlds with
movers, over a range of drive seeds, with closed-loop settings given as `--nav KEY=JSON`.

    scripts/navigator-tuning.py FIRST LAST [--nav KEY=JSON ...] [--jobs N]

Success is what the dynamic-eval tables count: reached the goal with no collision of any kind.
Prints one line per world (`world success of drives`) and the total. The navigator's defaults
were chosen with this script on seeds 1001-1100 and 2001-2100; seeds 1-50 are the report
seeds of `scripts/dynamic-eval.sh` (docs/dynamic-worlds.md). ROVER_SIM names a built binary
(default: target/release/rover-sim).
"""
import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

WORLDS = ["crossing.ron", "corridor.ron", "farmyard.ron", "complex-dynamic.ron"]


def fail(why):
    """A one-line error on stderr and exit 2, like rover-sim's own bad input."""
    print(f"error: {why}", file=sys.stderr)
    sys.exit(2)


def drive(binary, world, seed, nav):
    cmd = [binary, "drive", "--world", world, "--replan", "--seed", str(seed), "--json"]
    for kv in nav:
        cmd += ["--nav", kv]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        fail(f"{' '.join(cmd)}: {out.stderr.strip()}")
    e = json.loads(out.stdout)["execution"]
    return e["reached"] and e["collisions"] == 0 and e["mover_collisions"] == 0


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("first", type=int)
    p.add_argument("last", type=int)
    p.add_argument("--nav", action="append", default=[], metavar="KEY=JSON")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    a = p.parse_args()
    if a.last < a.first:
        fail("LAST must not be below FIRST")
    binary = os.environ.get("ROVER_SIM", "target/release/rover-sim")
    seeds = range(a.first, a.last + 1)
    total = 0
    with ThreadPoolExecutor(a.jobs) as pool:
        for world in WORLDS:
            ok = sum(pool.map(lambda s: drive(binary, world, s, a.nav), seeds))
            total += ok
            print(f"{world.removesuffix('.ron')} {ok} of {len(seeds)}", flush=True)
    print(f"total {total} of {len(seeds) * len(WORLDS)}")


if __name__ == "__main__":
    main()
