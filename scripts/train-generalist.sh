#!/usr/bin/env bash
# Trains the shipped generalist, assets/policies/generalist.safetensors: one IDDQN policy with
# the egocentric input, trained on the mixed generator's training seeds, that plans on worlds
# it never saw (`rover-sim --world W --pretrained` falls back to it for any world without a
# policy of its own). Prints the training time; the run folder (config, episodes, set.json
# with the environment steps per second) stays in OUT.
#
# Settings (environment):
#   TRAIN     training worlds               (default: gen:mixed:0..2000)
#   EPISODES  training episodes             (default: 60000)
#   ALGO      planner                       (default: iddqn)
#   SEED      seed                          (default: 1)
#   OUT       run folder parent             (default: runs/generalist)
#   ROVER_SIM the rover-sim binary          (default: built here with cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."

TRAIN=${TRAIN:-gen:mixed:0..2000}
EPISODES=${EPISODES:-60000}
ALGO=${ALGO:-iddqn}
SEED=${SEED:-1}
OUT=${OUT:-runs/generalist}
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi

started=$(date +%s)
"$ROVER_SIM" train --world "$TRAIN" --algo "$ALGO" --seed "$SEED" --episodes "$EPISODES" \
  --out "$OUT" | tee "$OUT.log"
elapsed=$(( $(date +%s) - started ))
run=$(sed -n 's/^wrote //p' "$OUT.log" | tail -1)
mkdir -p assets/policies
cp "$run/policy.safetensors" assets/policies/generalist.safetensors.tmp
mv assets/policies/generalist.safetensors.tmp assets/policies/generalist.safetensors
echo "generalist: $TRAIN, $ALGO seed $SEED, $EPISODES episodes: ${elapsed} s wall (building the worlds included); copied $run/policy.safetensors to assets/policies/generalist.safetensors"
