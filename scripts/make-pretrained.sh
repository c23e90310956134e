#!/usr/bin/env bash
# Trains the policies shipped in assets/policies/<world>.safetensors, one per bundled world,
# which `rover-sim --pretrained` drives without training. Re-runnable: every run trains from
# scratch and replaces the files (do it again whenever the learner's defaults change).
#
# Per world, seeds are tried in order until one gives the optimal path (the A* length, or on
# terrain the cost-aware A* time: `train` then learns from the `time` reward); failing
# that, the first seed whose path reaches the goal is kept; a world where none reaches the
# goal keeps its old file and makes the script exit 1.
#
# Settings (environment):
#   WORLDS    bundled worlds to train       (default: every bundled world)
#   SEEDS     seeds to try, in order        (default: 1 2 3)
#   ALGO      planner                       (default: iddqn)
#   EPISODES  training episodes             (default: the learner's default budget)
#   ROVER_SIM the rover-sim binary          (default: built here with cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/.."

WORLDS=${WORLDS:-"tiny simple complex orchard quarry crossing corridor farmyard complex-dynamic meadow sand-quarry"}
SEEDS=${SEEDS:-"1 2 3"}
ALGO=${ALGO:-iddqn}
if [ -z "${ROVER_SIM:-}" ]; then
  cargo build --release --quiet
  target_dir=$(cargo metadata --format-version 1 --no-deps |
    sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
  ROVER_SIM="$target_dir/release/rover-sim"
fi

mkdir -p assets/policies
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
missing=0
for world in $WORLDS; do
  chosen=""
  for seed in $SEEDS; do
    report="$work/$world-$seed.json"
    "$ROVER_SIM" train --world "$world.ron" --algo "$ALGO" --seed "$seed" \
      ${EPISODES:+--episodes "$EPISODES"} --out "$work" --json > "$report"
    length=$(sed -n 's/.*"path_length":\([0-9]*\).*/\1/p' "$report")
    if grep -q '"optimal":true' "$report"; then
      echo "$world: seed $seed gives the optimal path ($length moves)"
      chosen=$seed
      break
    elif grep -q '"reached_goal":true' "$report"; then
      echo "$world: seed $seed reaches the goal in $length moves (not optimal)"
      chosen=${chosen:-$seed}
    else
      echo "$world: seed $seed does not reach the goal"
    fi
  done
  if [ -z "$chosen" ]; then
    echo "$world: no seed of $SEEDS reaches the goal; assets/policies/$world.safetensors left as it was" >&2
    missing=1
    continue
  fi
  # Copy then rename, so a reader never sees half a file.
  cp "$work/${world}__${ALGO}__${chosen}/policy.safetensors" "assets/policies/.$world.tmp"
  mv "assets/policies/.$world.tmp" "assets/policies/$world.safetensors"
  echo "$world: wrote assets/policies/$world.safetensors (seed $chosen)"
done
exit $missing
