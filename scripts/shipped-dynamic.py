#!/usr/bin/env python3
"""The shipped planners for unseen worlds in the closed loop among movers, against A* on the
same drives: `rover-sim drive --replan` on each world and seed, once with `--planner astar`
(every repair by space-time A*) and once per policy with `--policy
assets/policies/NAME.safetensors` (the policy proposes repairs from the observed cells, from
the cell the rover has reached; the navigator takes a proposal that meets no predicted mover,
A* otherwise). A success reaches the goal with no contact of any kind.

usage: scripts/shipped-dynamic.py [ROVER_SIM] [--worlds crossing,farmyard] [--seeds 20]
       [--policies generalist,whole-map]
"""
import argparse
import json
import subprocess

parser = argparse.ArgumentParser()
parser.add_argument("rover_sim", nargs="?", default="target/release/rover-sim")
parser.add_argument("--worlds", default="crossing,farmyard")
parser.add_argument("--seeds", type=int, default=20)
parser.add_argument("--policies", default="generalist")
args = parser.parse_args()

print("| world | repairs by | success | mover / static contacts | repairs (by planner) | mean time of the successes, s |")
print("|---|---|---|---|---|---|")
for world in args.worlds.split(","):
    planners = [("A*", ["--planner", "astar"])] + [
        (name, ["--policy", f"assets/policies/{name}.safetensors"]) for name in args.policies.split(",")]
    for label, planner in planners:
        ok = movers = static = 0
        repairs, times = {}, []
        for seed in range(1, args.seeds + 1):
            out = subprocess.run([args.rover_sim, "drive", "--world", world, *planner, "--replan",
                                  "--seed", str(seed), "--json"],
                                 capture_output=True, text=True, check=True)
            e = json.loads(out.stdout)["execution"]
            good = e["reached"] and e["collisions"] == 0 and e["mover_collisions"] == 0
            ok += good
            movers += e["mover_collisions"]
            static += e["collisions"]
            if good:
                times.append(e["sim_seconds"])
            for k, v in e["planner_repairs"].items():
                repairs[k] = repairs.get(k, 0) + v
        by = ", ".join(f"{k} {v}" for k, v in sorted(repairs.items()))
        mean = sum(times) / len(times) if times else float("nan")
        print(f"| {world} | {label} | {ok}/{args.seeds} | {movers} / {static} | {by} | {mean:.1f} |")
