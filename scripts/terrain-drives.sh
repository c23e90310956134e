#!/usr/bin/env bash
# The ground's effect on a drive: on each terrain world, the cost-aware A* path (`drive
# --planner astar`) and the fewest-moves A* path (`--planner astar-moves`) driven in rapier2d
# with the default controller, and their simulated times to the goal, as one markdown table
# written to OUT (default docs/results/terrain/drives.md) and printed. The worlds: the bundled
# meadow.ron and sand-quarry.ron, and complex.ron on uniform grass (`ground: Grass` added), a
# world where the ground changes nothing but the pace.
#
#   scripts/terrain-drives.sh [OUT]
#
# Environment: ROVER_SIM (a built binary; default: cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-docs/results/terrain/drives.md}"
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# complex.ron with one ground everywhere: the same map, every cell the same cost.
sed -e 's/name: "complex"/name: "complex-grass"/' -e 's/^)$/    ground: Grass,\n)/' \
    worlds/complex.ron >"$work/complex-grass.ron"

table="$work/table.md"
{
    echo "| world | plan | moves | planned s | driven s | outcome | collisions | sooner |"
    echo "|---|---|---|---|---|---|---|---|"
} >"$table"
for world in meadow.ron sand-quarry.ron "$work/complex-grass.ron"; do
    for planner in astar-moves astar; do
        "$ROVER_SIM" drive --world "$world" --planner "$planner" --json >"$work/$planner.json"
    done
    python3 - "$work" "$(basename "$world" .ron)" >>"$table" <<'PY'
import json, sys
work, name = sys.argv[1], sys.argv[2]
runs = {p: json.load(open(f"{work}/{p}.json")) for p in ("astar-moves", "astar")}
base = runs["astar-moves"]["execution"]["sim_seconds"]
for planner, r in runs.items():
    p, e = r["planner"], r["execution"]
    sooner = "" if planner == "astar-moves" else f"{100 * (1 - e['sim_seconds'] / base):.1f}%"
    label = "fewest moves (astar-moves)" if planner == "astar-moves" else "cost-aware (astar)"
    print(f"| {name} | {label} | {p['path_length']} | {p['path_seconds']:.1f} | "
          f"{e['sim_seconds']:.1f} | {e['outcome']} | {e['collisions']} | {sooner} |")
PY
done
mkdir -p "$(dirname "$out")"
{
    echo "# Terrain: the fewest-moves and the cost-aware A* path driven"
    echo
    echo "Written by \`scripts/terrain-drives.sh\` with $("$ROVER_SIM" --version). Planned"
    echo "seconds come from the grid's cell costs; driven seconds are rapier2d's simulated time"
    echo "to the goal with the default controller (cruise 1.0 m/s). \"Sooner\": the cost-aware"
    echo "path's driven time below the fewest-moves path's."
    echo
    cat "$table"
} >"$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
