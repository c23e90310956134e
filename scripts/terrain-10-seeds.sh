#!/usr/bin/env bash
# IDDQN with its defaults over 10 seeds on the bundled terrain worlds (meadow.ron,
# sand-quarry.ron; on terrain the defaults are the `time` reward and the whole budget), and
# IDDQN with `--reward steps` beside it: how often each plans the cost-optimal path (as fast
# as the cost-aware A*). The eval folders stay in OUT (default
# runs/terrain-10-seeds); the summary table goes to docs/results/terrain/iddqn-10-seeds.md and
# is printed.
#
#   scripts/terrain-10-seeds.sh [OUT]
#
# Environment: SEEDS (10), JOBS (cores), ROVER_SIM (a built binary; default: cargo build).
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-runs/terrain-10-seeds}"
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi
flags=(--world meadow.ron sand-quarry.ron --algo iddqn --seeds "${SEEDS:-10}")
[[ -n "${JOBS:-}" ]] && flags+=(--jobs "$JOBS")
"$ROVER_SIM" eval "${flags[@]}" --out "$out/time" >/dev/null
"$ROVER_SIM" eval "${flags[@]}" --reward steps --out "$out/steps" >/dev/null
summary=docs/results/terrain/iddqn-10-seeds.md
mkdir -p "$(dirname "$summary")"
python3 - "$out" >"$summary.tmp" <<'PY'
import json, sys
out = sys.argv[1]
print("# IDDQN on the terrain worlds, 10 seeds\n")
print("Written by `scripts/terrain-10-seeds.sh`. \"Cost-optimal\": the greedy path is as fast")
print("as the cost-aware A* path on the grid's cell costs; seconds are the grid's.\n")
print("| world | reward | cost-optimal | reached | mean path s | cost-aware A* s | fewest-moves A* s | train s |")
print("|---|---|---|---|---|---|---|---|")
for reward in ("time", "steps"):
    results = json.load(open(f"{out}/{reward}/results.json"))
    by_world = {}
    for r in results["runs"]:
        by_world.setdefault(r["world"], []).append(r)
    for world, runs in by_world.items():
        p = [r["planner"] for r in runs]
        t = runs[0]["terrain"]
        reached = [x for x in p if x["reached_goal"]]
        mean = sum(x["path_seconds"] for x in reached) / max(1, len(reached))
        train = sum(x["train_seconds"] for x in p) / len(p)
        print(f"| {world} | {p[0]['config']['reward']} | {sum(x['optimal'] for x in p)} of {len(p)} | "
              f"{len(reached)} of {len(p)} | {mean:.1f} | {t['fastest_path_seconds']:.1f} | "
              f"{t['shortest_path_seconds']:.1f} | {train:.1f} |")
PY
mv "$summary.tmp" "$summary"
cat "$summary"
