#!/usr/bin/env bash
# The held-out benchmark: planners trained on generated worlds, judged on worlds they never
# saw (generated seeds from 1000000 up, the test range, and the bundled simple, complex,
# orchard and quarry). Three parts, each an `rover-sim eval --test` run:
#   OUT/main        every planner in ALGOS trained on the mixed generator, SEEDS seeds each
#   OUT/cross-KIND  trained on one generator only (CROSS_ALGOS, CROSS_SEEDS): the
#                   cross-generator matrix
#   OUT/guided      IDDQN with the A*-guided input (the next move of a shortest path): a
#                   different claim, reported apart
# and OUT/tables.md, the three assembled. Every run is deterministic per seed.
#
# Settings (environment):
#   EPISODES     training episodes per run          (default: 20000)
#   ALGOS        planners of the main table         (default: all)
#   SEEDS        seeds of the main table            (default: 2)
#   CROSS_ALGOS  planners of the matrix             (default: iddqn,ddqn)
#   CROSS_SEEDS  seeds of the matrix                (default: 1)
#   TRAIN        training seed range                (default: 0..2000)
#   TEST         test seed range                    (default: 1000000..1000200)
#   ROVER_SIM    the rover-sim binary               (default: built here)
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=${1:-runs/generalise}
EPISODES=${EPISODES:-20000}
ALGOS=${ALGOS:-all}
SEEDS=${SEEDS:-2}
CROSS_ALGOS=${CROSS_ALGOS:-iddqn,ddqn}
CROSS_SEEDS=${CROSS_SEEDS:-1}
TRAIN=${TRAIN:-0..2000}
TEST=${TEST:-1000000..1000200}
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi

tests=()
for kind in rocks orchard maze rooms; do tests+=(--test "gen:$kind:$TEST"); done
tests+=(--test simple,complex,orchard,quarry)

"$ROVER_SIM" eval --world "gen:mixed:$TRAIN" "${tests[@]}" --algo "$ALGOS" --seeds "$SEEDS" \
  --episodes "$EPISODES" --out "$OUT/main"
for kind in rocks orchard maze rooms; do
  "$ROVER_SIM" eval --world "gen:$kind:$TRAIN" "${tests[@]}" --algo "$CROSS_ALGOS" \
    --seeds "$CROSS_SEEDS" --episodes "$EPISODES" --out "$OUT/cross-$kind"
done
"$ROVER_SIM" eval --world "gen:mixed:$TRAIN" "${tests[@]}" --algo iddqn --seeds 1 \
  --episodes "$EPISODES" --set 'encoding={"kind":"egocentric-guided","k":9}' --out "$OUT/guided"

python3 scripts/generalise-tables.py "$OUT" > "$OUT/tables.md.tmp"
mv "$OUT/tables.md.tmp" "$OUT/tables.md"
echo "wrote $OUT/tables.md"
