#!/usr/bin/env bash
# The held-out benchmark: planners trained on generated worlds, judged on worlds they never
# saw (generated seeds from 1000000 up, the test range, and the bundled simple, complex,
# orchard and quarry). Three parts, each an `rover-sim eval --test` run:
#   OUT/main        every planner in ALGOS trained on the mixed generator, SEEDS seeds each
#   OUT/cross-KIND  trained on one generator only (CROSS_ALGOS, CROSS_SEEDS): the
#                   cross-generator matrix
#   OUT/guided      IDDQN with the A*-guided input (the next move of a shortest path): a
#                   different claim, reported apart
#   OUT/whole-map   the whole-map planner (WHOLE_MAP_ALGOS, SEEDS seeds) trained on the mixed
#                   generator, and OUT/whole-map-cross-KIND its cross-generator matrix
#                   (DDQN, one seed), each with WHOLE_MAP_EPISODES episodes
# and OUT/tables.md, all assembled. Every run is deterministic per seed.
#
# Settings (environment):
#   EPISODES     training episodes per run          (default: 20000)
#   ALGOS        planners of the main table         (default: all)
#   SEEDS        seeds of the main table            (default: 2)
#   CROSS_ALGOS  planners of the matrix             (default: iddqn,ddqn)
#   CROSS_SEEDS  seeds of the matrix                (default: 1)
#   TRAIN        training seed range                (default: 0..2000)
#   TEST         test seed range                    (default: 1000000..1000200)
#   PARTS        which parts run                    (default: main cross guided whole-map)
#   WHOLE_MAP_ALGOS     planners on the whole map   (default: ddqn,iddqn)
#   WHOLE_MAP_EPISODES  their training episodes     (default: 6000)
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
PARTS=${PARTS:-main cross guided whole-map}
WHOLE_MAP_ALGOS=${WHOLE_MAP_ALGOS:-ddqn,iddqn}
WHOLE_MAP_EPISODES=${WHOLE_MAP_EPISODES:-6000}
part() { [[ " $PARTS " == *" $1 "* ]]; }
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi

tests=()
for kind in rocks orchard maze rooms; do tests+=(--test "gen:$kind:$TEST"); done
tests+=(--test simple,complex,orchard,quarry)

if part main; then
  "$ROVER_SIM" eval --world "gen:mixed:$TRAIN" "${tests[@]}" --algo "$ALGOS" --seeds "$SEEDS" \
    --episodes "$EPISODES" --out "$OUT/main"
fi
if part cross; then
  for kind in rocks orchard maze rooms; do
    "$ROVER_SIM" eval --world "gen:$kind:$TRAIN" "${tests[@]}" --algo "$CROSS_ALGOS" \
      --seeds "$CROSS_SEEDS" --episodes "$EPISODES" --out "$OUT/cross-$kind"
  done
fi
if part guided; then
  "$ROVER_SIM" eval --world "gen:mixed:$TRAIN" "${tests[@]}" --algo iddqn --seeds 1 \
    --episodes "$EPISODES" --set 'encoding={"kind":"egocentric-guided","k":9}' --out "$OUT/guided"
fi
if part whole-map; then
  whole_map=(--set 'encoding={"kind":"whole-map"}' --episodes "$WHOLE_MAP_EPISODES")
  "$ROVER_SIM" eval --world "gen:mixed:$TRAIN" "${tests[@]}" --algo "$WHOLE_MAP_ALGOS" \
    --seeds "$SEEDS" "${whole_map[@]}" --out "$OUT/whole-map"
  for kind in rocks orchard maze rooms; do
    "$ROVER_SIM" eval --world "gen:$kind:$TRAIN" "${tests[@]}" --algo ddqn --seeds 1 \
      "${whole_map[@]}" --out "$OUT/whole-map-cross-$kind"
  done
fi

python3 scripts/generalise-tables.py "$OUT" > "$OUT/tables.md.tmp"
mv "$OUT/tables.md.tmp" "$OUT/tables.md"
echo "wrote $OUT/tables.md"
