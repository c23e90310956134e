#!/usr/bin/env python3
"""Assembles the held-out benchmark's tables (scripts/generalise.sh) from its held-out.json
files: the main table per test set and planner, the cross-generator matrix (success % of the
greedy rollout, mean over seeds and planners listed), and the A*-guided row."""
import json
import sys
from pathlib import Path


def load(folder):
    path = Path(folder) / "held-out.json"
    return json.loads(path.read_text()) if path.is_file() else None


def rows(result):
    """(test set, algo) -> list of test results over seeds."""
    out = {}
    for run in result["runs"]:
        for test in run["tests"]:
            out.setdefault((test["set"], run["algo"]), []).append((run, test))
    return out


def mean(values):
    values = [v for v in values if v is not None]
    return sum(values) / len(values) if values else None


def fmt(value, spec):
    return "-" if value is None else format(value, spec)


def table(result, title):
    print(f"### {title}\n")
    print(f"Trained on `{', '.join(result['train'])}` ({result['train_worlds']} worlds). {result['success_rule']}.\n")
    print("| test set | planner | seeds | success % | mean ratio | worst ratio | optimal % | driven: reached clean / driven | train s | env steps/s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (test_set, algo), entries in rows(result).items():
        s = [t["summary"] for _, t in entries]
        success = mean([100 * x["success_rate"] for x in s])
        worst = max((x["worst_ratio"] for x in s if x["worst_ratio"] is not None), default=None)
        optimal = mean([100 * x["optimal"] / max(x["tasks"], 1) for x in s])
        driven = sum(t["driven"] for _, t in entries)
        reached = sum(t["driven_reached"] for _, t in entries)
        train_s = mean([r["train_seconds"] for r, _ in entries])
        sps = mean([r["env_steps_per_second"] for r, _ in entries])
        print(f"| {test_set} ({s[0]['tasks']}) | {algo} | {len(s)} | {fmt(success, '.1f')} | "
              f"{fmt(mean([x['mean_ratio'] for x in s]), '.3f')} | {fmt(worst, '.2f')} | "
              f"{fmt(optimal, '.1f')} | {reached}/{driven} | {fmt(train_s, '.0f')} | {fmt(sps, '.0f')} |")
    print()


def matrix(out, prefix, main_result, title):
    """The cross-generator matrix of the runs OUT/PREFIX-KIND, with the mixed row from
    main_result's runs of the same planners."""
    kinds = ["rocks", "orchard", "maze", "rooms"]
    cross = {k: load(out / f"{prefix}-{k}") for k in kinds}
    if any(cross.values()):
        sets = None
        print(f"### {title}: success % on held-out worlds (mean over the planners and seeds of each row)\n")
        for kind, result in cross.items():
            if not result:
                continue
            by_set = {}
            for (test_set, _), entries in rows(result).items():
                by_set.setdefault(test_set, []).extend(100 * t["summary"]["success_rate"] for _, t in entries)
            if sets is None:
                sets = list(by_set)
                print("| trained on | " + " | ".join(sets) + " |")
                print("|---|" + "---|" * len(sets))
            print(f"| {kind} | " + " | ".join(fmt(mean(by_set.get(s, [])), ".1f") for s in sets) + " |")
        if main_result:
            # The same planners as the matrix, from the main table's runs.
            cross_algos = {algo for r in cross.values() if r for (_, algo) in rows(r)}
            by_set = {}
            for (test_set, algo), entries in rows(main_result).items():
                if algo in cross_algos:
                    by_set.setdefault(test_set, []).extend(100 * t["summary"]["success_rate"] for _, t in entries)
            label = ", ".join(sorted(cross_algos))
            print(f"| mixed (main table: {label}) | " + " | ".join(fmt(mean(by_set.get(s, [])), ".1f") for s in sets) + " |")
        print()


def main():
    out = Path(sys.argv[1])
    main_result = load(out / "main")
    if main_result:
        table(main_result, "Trained on the mixed generator")
    matrix(out, "cross", main_result, "Cross-generator matrix")
    guided = load(out / "guided")
    if guided:
        table(guided, "A*-guided input (the next move of a shortest path is part of the input: a different claim)")
    whole_map = load(out / "whole-map")
    if whole_map:
        table(whole_map, "The whole-map planner (value propagation over the whole grid), trained on the mixed generator")
    matrix(out, "whole-map-cross", whole_map, "The whole-map planner's cross-generator matrix")


if __name__ == "__main__":
    main()
