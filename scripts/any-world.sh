#!/usr/bin/env bash
# IDDQN and DDQN with their defaults over 3 seeds on a set of worlds that played no part in
# choosing the defaults (worlds/any-world/report/), summarised as one markdown table per
# world: optimal-path count, reached-goal count, mean extra moves over A*, episodes run and
# seconds. Written to OUT/any-world.md and printed; the eval output stays in OUT.
#
#   scripts/any-world.sh [OUT] [-- EVAL FLAGS...]
#
# Environment: SET (report; `report-fresh` the 24 fresh report worlds; `tune` the tuning set and the bundled worlds), SEEDS (3), ALGOS (iddqn,ddqn),
# JOBS (cores), ROVER_SIM (a built binary; default: cargo build --release). Flags after `--`
# go to `rover-sim eval` (for example `--set stop_when_stable=0` while tuning).
set -euo pipefail
cd "$(dirname "$0")/.."

out="runs/any-world-${SET:-report}"
if [[ $# -gt 0 && "$1" != "--" ]]; then
    out="$1"
    shift
fi
[[ "${1:-}" == "--" ]] && shift
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi

worlds=(worlds/any-world/"${SET:-report}"/*.ron)
# The tuning set also holds the bundled worlds, on which the first defaults were chosen.
[[ "${SET:-report}" == tune ]] && worlds+=(worlds/simple.ron worlds/complex.ron worlds/orchard.ron worlds/quarry.ron)
flags=(--world "${worlds[@]}" --algo "${ALGOS:-iddqn,ddqn}" --seeds "${SEEDS:-3}" --out "$out")
[[ -n "${JOBS:-}" ]] && flags+=(--jobs "$JOBS")
"$ROVER_SIM" eval "${flags[@]}" "$@" >/dev/null

python3 - "$out" "${worlds[@]}" <<'EOF' | tee "$out/any-world.md"
import csv, os, sys
out, worlds = sys.argv[1], sys.argv[2:]
rows = list(csv.DictReader(open(os.path.join(out, "runs.csv"))))
algos = list(dict.fromkeys(r["algo"] for r in rows))
names = list(dict.fromkeys(r["world"] for r in rows))
grid = {}
for r in rows:
    grid.setdefault(r["world"], r["shortest_path"])
head = "| world | A* moves |" + "".join(
    f" {a} optimal | {a} reached | {a} extra moves | {a} episodes | {a} s |" for a in algos)
print(head)
print("|---|---|" + "---|---|---|---|---|" * len(algos))
totals = {a: [0, 0, 0] for a in algos}
for w in names:
    line = f"| {w} | {grid[w]} |"
    for a in algos:
        runs = [r for r in rows if r["world"] == w and r["algo"] == a]
        opt = sum(r["optimal"] == "true" for r in runs)
        reached = [r for r in runs if r["reached_goal"] == "true"]
        extra = [int(r["path_length"]) - int(r["shortest_path"]) for r in reached]
        mean_extra = f"{sum(extra) / len(extra):.1f}" if extra else "-"
        episodes = sum(int(r["episodes"]) for r in runs) / len(runs)
        seconds = sum(float(r["train_seconds"]) for r in runs) / len(runs)
        line += f" {opt}/{len(runs)} | {len(reached)}/{len(runs)} | {mean_extra} | {episodes:.0f} | {seconds:.1f} |"
        totals[a][0] += opt
        totals[a][1] += len(reached)
        totals[a][2] += len(runs)
    print(line)
line = "| **all** | |"
for a in algos:
    opt, reached, n = totals[a]
    line += f" **{opt}/{n} ({100 * opt / n:.0f}%)** | {reached}/{n} | | | |"
print(line)
EOF
