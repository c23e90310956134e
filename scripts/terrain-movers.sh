#!/usr/bin/env bash
# Repairs among movers on terrain: on the four meadow worlds with one mover each
# (docs/results/terrain/worlds/), over seeds 1-SEEDS, the fastest A* path driven closed-loop
# (`drive --replan`) with the repairs weighing the ground (the default) and counting moves
# (`--nav weigh_ground=false`); per world and setting the successes (reached, no collision of
# any kind), the mean simulated time of the successes and the repairs, as one markdown table
# written to OUT (default docs/results/terrain/movers.md) and printed. About a minute.
#
#   scripts/terrain-movers.sh [OUT]
#
# Environment: SEEDS (10), ROVER_SIM (a built binary; default: cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."

out="${1:-docs/results/terrain/movers.md}"
if [[ -z "${ROVER_SIM:-}" ]]; then
    cargo build --release --quiet
    ROVER_SIM="${CARGO_TARGET_DIR:-target}/release/rover-sim"
fi
ROVER_SIM="$ROVER_SIM" SEEDS="${SEEDS:-10}" python3 - "$out" <<'PY'
import json, os, statistics, subprocess, sys

worlds = ["movers", "along", "crosser", "mudwalker"]
seeds = range(1, int(os.environ["SEEDS"]) + 1)
settings = [("weighing the ground", []), ("counting moves", ["--nav", "weigh_ground=false"])]
rows = ["| world | repairs | successes | mean s (successes) | repairs |", "|---|---|---|---|---|"]
means = {name: [] for name, _ in settings}
for world in worlds:
    path = f"docs/results/terrain/worlds/meadow-{world}.ron"
    for name, flags in settings:
        drives = []
        for seed in seeds:
            cmd = [os.environ["ROVER_SIM"], "drive", "--world", path, "--replan",
                   "--seed", str(seed), "--json", *flags]
            drives.append(json.loads(subprocess.run(cmd, check=True, capture_output=True,
                                                    text=True).stdout)["execution"])
        ok = [d for d in drives if d["outcome"] == "reached" and d["collisions"] == 0
              and d["mover_collisions"] == 0]
        mean = statistics.mean(d["sim_seconds"] for d in ok) if ok else float("nan")
        means[name].append(mean)
        rows.append(f"| meadow-{world} | {name} | {len(ok)} of {len(drives)} | {mean:.1f} | "
                    f"{sum(d['replans'] for d in drives)} |")
for name, _ in settings:
    rows.append(f"| all four | {name} | | {statistics.mean(means[name]):.1f} | |")
text = "\n".join(rows) + "\n"
header = ("# Repairs among movers on terrain\n\n"
          f"Written by `scripts/terrain-movers.sh` (seeds 1-{len(seeds)}): the fastest A* path of "
          "each world driven closed-loop with `drive --replan`, the repairs weighing the ground "
          "(the default) or counting moves (`--nav weigh_ground=false`). \"all four\" is the "
          "mean of the four worlds' means.\n\n")
with open(sys.argv[1], "w") as f:
    f.write(header + text)
print(text, end="")
PY
