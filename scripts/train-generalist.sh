#!/usr/bin/env bash
# Trains a shipped planner for worlds without a policy of their own, on the mixed generator's
# training seeds, so that it plans on worlds it never saw (`rover-sim --world W --pretrained`
# uses the whole-map planner where the grid fits it, the generalist elsewhere):
#   PLANNER=generalist  assets/policies/generalist.safetensors: IDDQN with the egocentric
#                       input (the default)
#   PLANNER=whole-map   assets/policies/whole-map.safetensors: DDQN on the whole-map
#                       planner's network (the `whole-map` encoding)
# Prints the training time; the run folder (config, episodes, set.json with the environment
# steps per second) stays in OUT.
#
# Settings (environment):
#   PLANNER   which planner                 (default: generalist)
#   TRAIN     training worlds               (default: gen:mixed:0..2000)
#   EPISODES  training episodes             (default: 60000; whole-map 6000)
#   ALGO      learner preset                (default: iddqn; whole-map ddqn)
#   SEED      seed                          (default: 1)
#   OUT       run folder parent             (default: runs/PLANNER)
#   ROVER_SIM the rover-sim binary          (default: built here with cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."

PLANNER=${PLANNER:-generalist}
case "$PLANNER" in
  generalist) defaults=(60000 iddqn); set_args=() ;;
  whole-map) defaults=(6000 ddqn); set_args=(--set 'encoding={"kind":"whole-map"}') ;;
  *) echo "PLANNER must be generalist or whole-map, got $PLANNER" >&2; exit 2 ;;
esac
TRAIN=${TRAIN:-gen:mixed:0..2000}
EPISODES=${EPISODES:-${defaults[0]}}
ALGO=${ALGO:-${defaults[1]}}
SEED=${SEED:-1}
OUT=${OUT:-runs/$PLANNER}
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi

mkdir -p "$(dirname "$OUT")"
started=$(date +%s)
"$ROVER_SIM" train --world "$TRAIN" --algo "$ALGO" --seed "$SEED" --episodes "$EPISODES" \
  "${set_args[@]}" --out "$OUT" | tee "$OUT.log"
elapsed=$(( $(date +%s) - started ))
run=$(sed -n 's/^wrote //p' "$OUT.log" | tail -1)
mkdir -p assets/policies
file="assets/policies/$PLANNER.safetensors"
cp "$run/policy.safetensors" "$file.tmp"
mv "$file.tmp" "$file"
echo "$PLANNER: $TRAIN, $ALGO seed $SEED, $EPISODES episodes: ${elapsed} s wall (building the worlds included); copied $run/policy.safetensors to $file"
