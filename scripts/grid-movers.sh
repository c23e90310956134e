#!/usr/bin/env bash
# The paper's planners trained and judged among movers on the grid: for each bundled dynamic
# world and each training variant (the static grid as today; the grid with its movers and the
# one-hot input; the grid with its movers and the egocentric input with mover layers), IDDQN
# over SEEDS training seeds, each policy judged on drive seeds 1..=JUDGE (`plan
# --among-movers`), beside two A* baselines on the same movers (the static path walked blind;
# A* replanned at every move around the movers' cells).
# Writes OUT/runs.jsonl (one line per policy) and OUT/table.md, and prints the table.
#
#   scripts/grid-movers.sh [OUT]
#
# Environment: SEEDS (3), JUDGE (50), WORLDS (crossing corridor farmyard complex-dynamic),
# ALGO (iddqn), ROVER_SIM (a built binary; default: cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-runs/grid-movers}"
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi
mkdir -p "$out"
: > "$out/runs.jsonl"
algo="${ALGO:-iddqn}"
ego='encoding={"kind":"egocentric","k":9,"movers":true}'
for world in ${WORLDS:-crossing corridor farmyard complex-dynamic}; do
    for variant in static onehot-movers egocentric-movers; do
        case "$variant" in
            static) flags=() ;;
            onehot-movers) flags=(--set grid_movers=true) ;;
            egocentric-movers) flags=(--set grid_movers=true --set "$ego" --set 'hidden=[64,64]') ;;
        esac
        for seed in $(seq 1 "${SEEDS:-3}"); do
            dir="$out/$variant"
            started=$(date +%s.%N)
            "$ROVER_SIM" train --world "$world.ron" --algo "$algo" --seed "$seed" --out "$dir" "${flags[@]}" >/dev/null
            seconds=$(python3 -c "import time; print(round(time.time() - $started, 1))")
            policy="$dir/${world}__${algo}__${seed}/policy.safetensors"
            "$ROVER_SIM" plan --world "$world.ron" --policy "$policy" --among-movers "${JUDGE:-50}" --json |
                python3 -c "import json, sys; v = json.load(sys.stdin); v.update(variant='$variant', seed=$seed, train_wall_seconds=$seconds); print(json.dumps(v))" >> "$out/runs.jsonl"
            echo "$world $variant seed $seed done (${seconds} s)" >&2
        done
    done
done

python3 - "$out" <<'PY' | tee "$out/table.md"
import json, sys
out = sys.argv[1]
runs = [json.loads(l) for l in open(f"{out}/runs.jsonl")]
worlds = list(dict.fromkeys(r["world"] for r in runs))
variants = list(dict.fromkeys(r["variant"] for r in runs))
judge = runs[0]["seeds"]
print(f"Reached the goal without meeting a mover, on the grid, over drive seeds 1..={judge} per policy "
      f"(summed over training seeds; in brackets: runs that met a mover).\n")
print("| world | A* moves | A* blind | A* replanning | " + " | ".join(variants) + " |")
print("|---|---|---|---|" + "---|" * len(variants))
for w in worlds:
    rw = [r for r in runs if r["world"] == w]
    base = {p["planner"]: p for p in rw[0]["planners"][1:]}
    # Runs before 2026-12-22 named the replanning baseline "astar-replanning".
    base.setdefault("astar-replan", base.get("astar-replanning"))
    line = f"| {w} | {rw[0]['shortest_path']} |"
    for name in ["astar-blind", "astar-replan"]:
        line += f" {base[name]['reached']}/{judge} ({base[name]['mover_hits']}) |"
    for v in variants:
        rv = [r for r in rw if r["variant"] == v]
        pol = [r["planners"][0] for r in rv]
        reached = sum(p["reached"] for p in pol)
        hits = sum(p["mover_hits"] for p in pol)
        line += f" {reached}/{judge * len(pol)} ({hits}) |"
    print(line)
PY
