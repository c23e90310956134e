#!/usr/bin/env bash
# The dynamic-worlds benchmark: on each bundled world with movers, over SEEDS seeds, A* driven
# blind, A* repaired while driving, and each trained planner (ALGOS) driven closed-loop; one
# table per world (success = reached the goal with no collision of any kind, collisions, time,
# distance, repairs). The eval output stays in OUT; the tables go to OUT/dynamic.md and stdout,
# every drive to OUT/drives.csv.
#
#   scripts/dynamic-eval.sh [OUT] [-- EVAL FLAGS...]
#
# Environment: SEEDS (50), ALGOS (iddqn), JOBS (cores), ROVER_SIM (a built binary; default:
# cargo build --release). Flags after `--` go to `rover-sim eval` (e.g. `--resume` to keep the
# runs an interrupted benchmark finished). About 9 minutes on 2 cores with the defaults (105 of
# the 200 runs took 4 min 25 s), nearly all of it training.
set -euo pipefail
cd "$(dirname "$0")/.."

out="runs/dynamic-eval"
if [[ $# -gt 0 && "$1" != "--" ]]; then
    out="$1"
    shift
fi
[[ "${1:-}" == "--" ]] && shift
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi
flags=(--world crossing.ron corridor.ron farmyard.ron complex-dynamic.ron
    --algo "${ALGOS:-iddqn}" --seeds "${SEEDS:-50}" --out "$out")
[[ -n "${JOBS:-}" ]] && flags+=(--jobs "$JOBS")
"$ROVER_SIM" eval "${flags[@]}" "$@" >/dev/null
# Every drive, one row each.
python3 scripts/dynamic-drives-csv.py "$out/results.json" > "$out/drives.csv"
# The per-world driving tables of tables.md, with their headings.
awk '/^### .*: driving among/{on=1} /^## /{on=0} on' "$out/tables.md" | tee "$out/dynamic.md"
