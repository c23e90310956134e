#!/usr/bin/env python3
"""Every drive of a dynamic-worlds `eval` (its results.json) as one CSV row: the A* baselines
(blind and repaired) first, then each trained planner's closed-loop drive.

    scripts/dynamic-drives-csv.py RESULTS_JSON > drives.csv
"""
import csv
import json
import sys

FIELDS = ["world", "planner", "seed", "outcome", "reached", "collisions", "mover_collisions",
          "sim_seconds", "distance_m", "replans", "stopped_seconds", "min_mover_clearance_m",
          "planner_repairs"]


def row(world, planner, seed, e):
    repairs = ";".join(f"{k}={v}" for k, v in sorted((e.get("planner_repairs") or {}).items()))
    return [world, planner, seed, e["outcome"], e["reached"], e["collisions"],
            e["mover_collisions"], round(e["sim_seconds"], 3), round(e["distance_m"], 3),
            e["replans"], round(e["stopped_seconds"], 3), e["min_mover_clearance_m"], repairs]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip())
    with open(sys.argv[1]) as f:
        results = json.load(f)
    out = csv.writer(sys.stdout, lineterminator="\n")
    out.writerow(FIELDS)
    for b in results["baselines"]:
        out.writerow(row(b["world"], b["planner"], b["seed"], b["execution"]))
    for r in results["runs"]:
        if r.get("execution") is None:
            continue
        planner = f"{r['planner']['algo']}-closed-loop"
        out.writerow(row(r["world"], planner, r["planner"]["seed"], r["execution"]))


if __name__ == "__main__":
    main()
